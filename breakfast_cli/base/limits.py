"""Every documented cap on what a user can ask for, in one place (README, "Limits").

The command layer checks options against these before anything runs
(cli_support.check_options); the library checks them again where a caller
could pass a value directly.  Each cap bounds time or memory; none is close
to what the paper's experiments need (15 days, 50-200 samples, 10-100 seeds).
"""

MAX_SEED = 2**32 - 1  # numpy's and random's seeds; seed * 1000 + day stays exact
MAX_SEEDS = 10_000  # seeds in one --seeds range (a creativity run per seed takes milliseconds)
MAX_SIM_SEEDS = 1_000  # seeds of a simulated protocol (each a household history of minutes)
MAX_DAYS = 365  # days of a protocol, the STM window k and --stm-every: a year (symbolic: ~3 s; the paper: 15)
MAX_COUNT = 1_000  # surprises asked for at once
MAX_SAMPLES = 1_000_000  # raw samples per creativity run (about 450 MB at the peak)
MAX_JITTERS = 100  # values in one --jitters list
MAX_JITTER = 100.0  # a variance of 100 on a 0/1 dimension is already noise: every object a coin flip
MAX_IMAGES = 10_000  # synthetic captures rendered for perception train/eval (about 0.2 s each)
MAX_VIEWS = 16  # head poses of one capture
MAX_WORKERS = 64  # parallel processes
MAX_OBJECTS = 4_096  # objects in a catalog (an LV dimension each; the shipped one has 27)
MAX_BREAKFASTS = 10_000  # breakfasts in a memory, a preset or a shard's run (the paper's largest: 20)
NAME_MAX = 255  # bytes in one file name (ext4, APFS, NTFS)
PATH_MAX = 4096  # bytes in a path (Linux)
