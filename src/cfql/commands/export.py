"""``cfql export``: a learned policy as a C header the Arduino example can include.

Learn in simulation, flash to the robot: ``cfql export --policy run/policy.json --format c-header
--out policy.h``.
"""

from __future__ import annotations

import argparse

from cfql.commands._common import input_file, output_file
from cfql.fileio import atomic_write_bytes
from cfql.policy import c_header, load_policy


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="export a policy file as a C header", description=__doc__)
    p.add_argument("--policy", required=True, help="policy file saved by `cfql learn`")
    p.add_argument("--format", required=True, choices=("c-header",))
    p.add_argument("--out", required=True, help="the header file to write")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out = args.out
    # A folder, device, FIFO or symlink to one is refused before the policy is even read, so
    # `--out /dev/null` can never replace the device with a regular file.
    target = output_file(out, "--out")
    policy = load_policy(input_file(args.policy, "--policy"))
    atomic_write_bytes(target, c_header(policy).encode())
    print(f"export: {policy.agent} policy -> {out}")
    return 0
