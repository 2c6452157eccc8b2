"""fdm.paper holds the paper's published numbers: each appears in the paper's text
(../shared/paper.md, laid beside the checkout for sessions and CI)."""
import os

import pytest

from fdm import paper

PAPER = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "..", "shared", "paper.md")


@pytest.mark.skipif(not os.path.exists(PAPER), reason="the paper is laid beside the checkout (../shared/paper.md)")
def test_every_published_value_is_in_the_paper():
    text = open(PAPER, encoding="utf-8").read()
    for name in ("PHI", "SIGMA_XX", "SIGMA_YY", "EPS_EFF", "D_H", "D_V"):
        v = getattr(paper, name)
        assert f"{v:g}" in text, (name, v)
