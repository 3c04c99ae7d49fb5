"""The out-of-order encounter schedule of ``bench overlap`` on event logs with known makespans."""

import pytest
from heteroagg.bench.overlap import encounter_dependencies, overlapped_wall_time


def test_dependencies_are_shared_aggregates_and_the_last_aggregation():
    #      0       1       2       3 (after the aggregation 1)   4
    ids = [(1, 2), (3, 4), (1, 5), (6, 7), (6, 8)]
    agg = [False, True, False, False, False]
    deps = encounter_dependencies([a for a, _ in ids], [b for _, b in ids], agg)
    assert deps == [(), (), (0, 1), (1,), (1, 3)]


def test_independent_encounters_share_two_cores():
    deps = encounter_dependencies([1, 3, 1, 6], [2, 4, 5, 7], [False] * 4)
    # 0 ∥ 1 on [0, 10]; 2 waits for 0 (aggregate 1), 3 for nobody: both on [10, 20]
    assert overlapped_wall_time([10.0] * 4, deps, 2) == 20.0
    # one long encounter and three short independent ones: the short ones fill the other core
    deps = encounter_dependencies([1, 3, 5, 7], [2, 4, 6, 8], [False] * 4)
    assert overlapped_wall_time([30.0, 5.0, 5.0, 5.0], deps, 2) == 30.0
    assert overlapped_wall_time([30.0, 5.0, 5.0, 5.0], deps, 4) == 30.0


def test_no_speed_up_when_every_encounter_involves_the_same_cluster():
    n = 6
    deps = encounter_dependencies([1] * n, list(range(2, 2 + n)), [False] * n)
    wall = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    assert overlapped_wall_time(wall, deps, 2) == sum(wall)


def test_an_aggregation_is_a_barrier_and_lookahead_one_is_sequential():
    deps = encounter_dependencies([1, 3, 5, 7], [2, 4, 6, 8], [False, True, False, False])
    # 0 ∥ 1 on [0, 4]; 2 and 3 wait for the aggregation 1 and then run side by side
    assert overlapped_wall_time([4.0, 4.0, 4.0, 4.0], deps, 2) == 8.0
    free = encounter_dependencies([1, 3, 5, 7], [2, 4, 6, 8], [False] * 4)
    assert overlapped_wall_time([1.0, 2.0, 3.0, 4.0], free, 2, lookahead=1) == 10.0
    assert overlapped_wall_time([1.0, 2.0, 3.0, 4.0], free, 1) == 10.0
    with pytest.raises(ValueError, match="workers"):
        overlapped_wall_time([1.0], [()], 0)
