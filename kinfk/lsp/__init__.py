"""``kinfk lsp``: a language server for ``.urdf``, ``.urdf.xacro`` and ``.xacro`` files (pygls 2.x,
``pip install 'kinfk[lsp]'``).

A presentation layer like :mod:`kinfk.cli` and :mod:`kinfk.view`: it shows ``kinfk check``'s
findings as diagnostics, and nothing below it imports it. The modules:

- :mod:`.buffer_check`: the findings of an unsaved buffer, exactly as ``kinfk check`` finds them
  for the file (its config file, its suppression comments), and the hover texts of its model; runs
  in the worker process.
- :mod:`.worker`: that process, stopped and replaced when a buffer runs past its time budget.
- :mod:`.ranges`: a finding's line -> the element's start tag, or the attribute it names.
- :mod:`.diagnostics`, :mod:`.actions`, :mod:`.hover`, :mod:`.definition`: the LSP features.
- :mod:`.server`: the pygls server that ties them together (imported only by ``kinfk lsp``).
"""
