"""The pages of `reports/`: each module holds a report's ``render(data, out_dir, made) -> [paths]``
and ``headline(data) -> str`` (and the plots and Markdown lines they are made of), reading nothing
but ``data``. The studies that make ``data`` are in `cases`; `reporting.registry` names both.

No module of this package imports `cases` (tests/test_layering.py): a constant a page quotes from
its study (a grid, a radius) is kept in the page and listed in its ``FROM_STUDY`` (the page's
name -> the expression in the study module of the same name), which tests/test_layering.py
evaluates there and compares.
"""
