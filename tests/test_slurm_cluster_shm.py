"""The test cluster's guard against MPICH segments left by dead steps (tests/slurm_cluster.py,
issue 15): a leftover ``/dev/shm/mpich_shm_<world id>_<node>`` of the same name hangs a step in
MPI_Init, so the cluster's job ids start past every leftover and its Epilog removes a job's own."""

from __future__ import annotations

from slurm_cluster import first_free_job_id, mpich_segments, mpich_world_id, remove_job_segments


def _plant(shm, *names):
    for name in names:
        (shm / name).write_bytes(b"")


def test_world_id_is_mpichs_name_of_a_pmi2_step():
    # job 2 step 0 of the test cluster: both hung ranks had /dev/shm/mpich_shm_281e0ec3_0 mapped
    # (/proc/<pid>/maps); FNV-1a of "1.0" likewise named job 1's leftover
    assert mpich_world_id("2.0") == 0x281E0EC3
    assert mpich_world_id("1.0") == 0xEB421BF2


def test_first_job_id_skips_jobs_whose_step_names_are_taken(tmp_path):
    assert first_free_job_id(tmp_path) == 1
    _plant(tmp_path, "mpich_shm_12d0_0", f"mpich_shm_{mpich_world_id('77.0') + 1:x}_0", "other_file")
    assert first_free_job_id(tmp_path) == 1  # segments of no job id in reach, and non-segments
    _plant(tmp_path, f"mpich_shm_{mpich_world_id('2.0'):x}_0")
    assert first_free_job_id(tmp_path) == 3
    _plant(tmp_path, f"mpich_vci_{mpich_world_id('40.63'):x}_1")  # the last step kept free, node 1
    assert first_free_job_id(tmp_path) == 41
    assert first_free_job_id(tmp_path, jobs=10) == 3  # 40 is out of a 10-job span from 3


def test_epilog_removes_only_the_jobs_own_segments(tmp_path):
    mine = [f"mpich_shm_{mpich_world_id('7.0'):x}_0", f"mpich_shm_{mpich_world_id('7.2'):x}_0",
            f"mpich_vci_{mpich_world_id('7.2'):x}_0"]
    others = [f"mpich_shm_{mpich_world_id('17.0'):x}_0", f"mpich_shm_{mpich_world_id('8.7'):x}_0",
              "mpich_shm_12d0_0"]
    _plant(tmp_path, *mine, *others)
    assert sorted(p.name for p in remove_job_segments(7, tmp_path)) == sorted(mine)
    assert sorted(p.name for paths in mpich_segments(tmp_path).values() for p in paths) == sorted(others)
