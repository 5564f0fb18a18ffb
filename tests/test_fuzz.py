"""A seeded fuzz of the CLI (issue 8), small enough for `make test` (about 40 s): hostile
values for every command and option, and corrupted files of every kind the tool reads.
No traceback, no exit code but 0 and 2, no hang, one line after `error:`, and a rejected
command leaves the store as it was.  bench/bench_fuzz.py runs the same generators at scale."""

import random

import pytest

import fuzz_cases as fc

CLI_CASES = 160
FILE_CASES_PER_KIND = 8


@pytest.fixture(scope="module")
def template(tmp_path_factory):
    return fc.build_template(tmp_path_factory.mktemp("fuzz") / "template")


def _report(outcomes) -> str:
    bad = [o for o in outcomes if o.failures]
    return "\n".join(f"{o.failures} exit={o.exit_code}: breakfast {' '.join(o.args)[:300]}\n  {o.stderr[:300]}"
                     for o in bad[:10])


@pytest.mark.slow
def test_fuzz_command_lines(template, tmp_path):
    rng = random.Random(8)
    outcomes = [fc.run_cli_case(rng, template, tmp_path) for _ in range(CLI_CASES)]
    assert not [o for o in outcomes if o.failures], _report(outcomes)
    codes = {o.exit_code for o in outcomes}
    assert codes == {0, 2}  # the generator reaches both accepted and rejected invocations


@pytest.mark.slow
@pytest.mark.parametrize("kind", fc.FILE_KINDS)
def test_fuzz_corrupted_files(template, tmp_path, kind):
    rng = random.Random(kind)
    recipes = rng.sample(fc.RECIPES, FILE_CASES_PER_KIND)
    outcomes = [fc.run_file_case(kind, r, rng.randrange(10**6), template, tmp_path) for r in recipes]
    assert not [o for o in outcomes if o.failures], _report(outcomes)
