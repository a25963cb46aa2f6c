"""A 10⁷-state batch holds no memory beyond its output.

Run in a fresh interpreter so that the process's peak resident size
(ru_maxrss, a high-water mark) starts from this test's own inputs, not from
whatever earlier tests touched.
"""

import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent(
    """
    import resource, numpy as np, hydroarm
    n = 10_000_000
    arm = hydroarm.Arm()
    d = np.linspace(0.12, 0.28, 1000)
    base = np.column_stack([np.linspace(-1, 1, 1000), d, d[::-1]])
    q = np.tile(base, (n // 1000, 1))          # 240 MB of valid states
    zero = np.zeros(3)                          # rates broadcast to every row
    q.sum()                                     # touch the input pages
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    tau = arm.inverse_dynamics(q, zero, zero)
    tau[-1].sum()
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    assert tau.shape == (n, 3) and np.isfinite(tau).all()
    print(after - before, tau.nbytes)
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="ru_maxrss in kB is Linux's unit")
def test_ten_million_state_batch_holds_only_its_output():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    grown, out_bytes = map(int, out.stdout.split())
    # The output (240 MB) plus a little slack for thread stacks and pages of
    # the interpreter; a copy of the input or a Rust-side buffer of the batch
    # would add another 240 MB.
    assert grown < out_bytes + 32 * 2**20, f"peak resident size grew by {grown / 2**20:.0f} MiB for a {out_bytes / 2**20:.0f} MiB result"
