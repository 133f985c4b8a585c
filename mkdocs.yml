# planview's documentation site. Build it from the repository root:
#   pip install mkdocs mkdocs-material "mkdocstrings[python]"
#   mkdocs build --strict        # writes build/site
site_name: planview
site_description: Monocular plan views, fast per-class rasterization of 3D object estimates
docs_dir: docs
site_dir: build/site
strict: true
exclude_docs: |
  *.py
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            extensions:
              - docs/griffe_stub_overloads.py:StubOverloads
            docstring_style: null
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            merge_init_into_class: true
            show_signature_annotations: false
            separate_signature: true
            show_overloads: false
            filters: ["!^_"]
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: info
nav:
  - Home: index.md
  - Guide:
      - Conventions: conventions.md
      - Rendering boxes: rendering.md
      - Map layers and history: layers.md
      - Views: views.md
      - Scene specs and data loaders: specs.md
  - Datasets:
      - Real logs: real_logs.md
      - KITTI input: kitti.md
  - More:
      - Front-view depth map: front_depth.md
      - Metrics: metrics.md
      - Differentiable rendering: differentiable.md
      - Pictures: pictures.md
      - Command line: cli.md
      - C++ and CMake: cpp.md
      - Robustness: robustness.md
  - API reference: api.md
