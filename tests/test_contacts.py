import numpy as np
import pytest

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


def test_known_opened_gap_is_not_taken_for_a_contact():
    """Disks in a row with gaps 5e-13, 5e-13 (contacts), 1e-9 (a contact just
    opened) and 1e-4 (the next open pair, beyond the 1e-5 search reach). The
    widest jump is 1e-9 -> 1e-5, so the default search counts the opened pair
    as a contact (this happened to soft-protocol packings at N = 1024); a search
    limited below the known opened gap splits between 5e-13 and 1e-9."""
    from packings import find_contacts

    gaps = [5e-13, 5e-13, 1e-9, 1e-4]
    x = np.concatenate([[0.0], np.cumsum(1.0 + np.array(gaps))])
    position = np.stack([x + 1.0, np.full_like(x, 2.0)], axis=1)
    radius = np.full(len(x), 0.5)
    box = np.array([20.0, 20.0])
    default = find_contacts(position, radius, box)
    assert default.largest_contact_gap == pytest.approx(1e-9, rel=1e-3)
    limited = find_contacts(position, radius, box, search=1e-10)
    assert limited.largest_contact_gap < 1e-11
    assert limited.smallest_open_gap == pytest.approx(1e-9, rel=1e-3)
