"""Running the robot experiments' setups as independent tasks, here or on a cluster.
May import sessions and everything below; never env, experiments, gui or command_line.

    tasks.py    the one task function every engine runs (a setup, a teaching trial)
    engines.py  where tasks run: in this process, a local process pool, or Dask (dask_engine.py)
    runner.py   run a list of tasks with a progress bar; collect results and failures
    shards.py   --shard K/N files and merging them back into one run
    blas.py     one BLAS thread per worker process

Nothing here imports numpy, pybullet or dask at module level: the CLI stays light.
"""
