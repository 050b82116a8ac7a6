import operator

import pytest

from agents.pool import check_jobs, run_tasks


def test_tasks_come_back_in_order_from_the_pool_and_here():
    tasks = [(i, 10 * i) for i in range(7)]
    want = [11 * i for i in range(7)]
    assert run_tasks(operator.add, tasks, jobs=1) == want
    assert run_tasks(operator.add, tasks, jobs=2) == want
    assert run_tasks(operator.add, [], jobs=2) == []


def test_bad_jobs_are_refused():
    for jobs in (0, -1, 1.5, True, "2"):
        with pytest.raises(ValueError, match="jobs"):
            check_jobs(jobs)
    with pytest.raises(ValueError, match="jobs"):
        run_tasks(operator.add, [(1, 2)], jobs=0)


def test_each_result_is_reported_as_its_task_ends():
    tasks = [(i, 1) for i in range(5)]
    for jobs in (1, 2):
        seen: dict[int, int] = {}
        results = run_tasks(operator.add, tasks, jobs=jobs, on_result=seen.__setitem__)
        assert seen == dict(enumerate(results)) and results == [i + 1 for i in range(5)]
