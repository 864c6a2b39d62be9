format: jb-book
root: book/intro
parts:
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
      - file: notebooks/07-second-iteration
      - file: notebooks/08-conclusions-and-beyond
  - caption: Beyond the paper
    chapters:
      - file: notebooks/09-learning-from-the-measured-error
      - file: notebooks/10-rig-variants
      - file: notebooks/11-your-own-periodic-system
  - caption: Reference
    chapters:
      - file: book/claims
      - file: book/notation
      - file: book/reproduction-notes
      - file: book/references
      - file: book/api/index
        sections:
          - file: book/api/ident
          - file: book/api/repetitive
          - file: book/api/lifted
          - file: book/api/learning
          - file: book/api/target
          - file: book/api/evaluation
          - file: book/api/logs
          - file: book/api/model_io
          - file: book/api/nominal
          - file: book/api/structure
          - file: book/api/validation
          - file: book/api/stability
          - file: book/api/controller_file
          - file: book/api/export
          - file: book/api/commands
          - file: book/api/checks
          - file: book/api/rig
          - file: book/api/cam
          - file: book/api/designs
          - file: book/api/selection
          - file: book/api/baseline
          - file: book/api/iteration
          - file: book/api/procedure
          - file: book/api/engine
