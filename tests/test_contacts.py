import numpy as np

from packings.contacts import backbone, maxwell_count


def test_backbone_removes_rattlers_iteratively():
    # a triangle-free chain hanging off a K4: the chain peels off one by one
    i = np.array([0, 0, 0, 1, 1, 2, 3, 4])
    j = np.array([1, 2, 3, 2, 3, 3, 4, 5])
    rattler, kept = backbone(6, i, j)
    assert rattler.tolist() == [False, False, False, False, True, True]
    assert kept.sum() == 6


def test_maxwell_count_names():
    assert maxwell_count(9, 5) == "jammed"
    assert maxwell_count(8, 5) == "paper"
    assert maxwell_count(11, 5) == "hyperstatic (+2)"
    assert maxwell_count(5, 5) == "hypostatic (-4)"
