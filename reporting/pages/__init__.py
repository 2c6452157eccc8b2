"""The pages of `reports/`: each module holds a report's ``render(data, out_dir, made) -> [paths]``
and ``headline(data) -> str`` (and the plots and Markdown lines they are made of), reading nothing
but ``data``. The studies that make ``data`` are in `cases`; `reporting.registry` names both.

No module of this package imports `cases` (tests/test_layering.py): a constant a page quotes from
its study (a grid, a radius, a command, an introduction) is declared in the study's ``QUOTED`` and
reaches the page as ``data["quoted"]`` (`reporting.registry.page_data`); a page calls that dict
``q`` and reads exactly the names the study declares (tests/test_layering.py). What is the page's
own (a title, a plot style, the columns of a table) stays in the page.
"""
