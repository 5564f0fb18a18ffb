"""The second campaign's families, a few seeded cases each (bench/bench_fuzz.py runs them at
scale): tampered shards, special-file outputs, scheduler peers, large inputs, a full disk (root
only), stdout faults and odd Unicode all end in one line or a clean success, never a traceback,
and nothing lands outside the directory named or replaces a special file."""

import pytest

import fuzz_cases as fc
import fuzz_hardening as fh

CASES_PER_FAMILY = 4


@pytest.fixture(scope="module")
def template(tmp_path_factory):
    root = tmp_path_factory.mktemp("fuzz2") / "template"
    return fh.build_extras(root, fc.build_template(root))


@pytest.mark.slow
@pytest.mark.parametrize("family", fh.FAMILIES)
def test_family(template, tmp_path, family):
    if family == "disk full" and not fh.can_mount():
        pytest.skip("mounting a small tmpfs needs root on Linux")
    outcomes = [fh.run_family_case(family, seed, template, tmp_path) for seed in range(CASES_PER_FAMILY)]
    bad = [o for o in outcomes if o.failures]
    assert not bad, "\n".join(f"{o.failures} exit={o.exit_code}: {' '.join(map(str, o.args))[:200]}\n  {o.stderr[:200]}"
                              for o in bad)
