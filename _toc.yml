format: jb-book
root: book/intro
parts:
  - caption: Before you read
    chapters:
      - file: book/reading
      - file: book/notation
  # Not numbered: Sphinx would number the chapters from 1 (02-system-description as "1."), and
  # neither Jupyter Book 1 nor Sphinx can start the numbering at 2; each notebook's title names
  # its section of the paper instead ("... (Section 2)"), as its file prefix does.
  - caption: The paper, section by section
    chapters:
      - file: notebooks/02-system-description
      - file: notebooks/03-problem-formulation
      - file: notebooks/04-periodic-identification
      - file: notebooks/05-periodic-repetitive-control
      - file: notebooks/06-first-iteration
      - file: notebooks/06-modified-method
      - file: notebooks/07-second-iteration
      - file: notebooks/07-what-decides
      - file: notebooks/08-conclusions-and-beyond
  - caption: Beyond the paper
    chapters:
      - file: notebooks/09-learning-from-the-measured-error
      - file: notebooks/10-rig-variants
      - file: notebooks/11-your-own-periodic-system
  - caption: Reference
    chapters:
      - file: book/claims
      - file: book/reproduction-notes
      - file: book/references
      - file: book/api/index
        sections:
          - file: book/api/core
          - file: book/api/files
          - file: book/api/deploy
          - file: book/api/rig
          - file: book/api/experiments
          - file: book/api/studies
          - file: book/api/report
          - file: book/api/cli
