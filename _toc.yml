format: jb-book
root: book/intro
parts:
  - caption: The paper, section by section
    numbered: true
    chapters:
      - file: notebooks/02-system-description
      - file: notebooks/03-problem-formulation
      - file: notebooks/04-periodic-identification
      - file: notebooks/05-periodic-repetitive-control
      - file: notebooks/06-first-iteration
      - file: notebooks/07-second-iteration
      - file: notebooks/08-conclusions-and-beyond
  - caption: Reference
    chapters:
      - file: book/notation
      - file: book/reproduction-notes
      - file: book/references
