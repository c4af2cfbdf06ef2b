"""``cfql export``: a learned policy as a C header the Arduino example can include.

Learn in simulation, flash to the robot: ``cfql export --policy run/policy.json --format c-header
--out policy.h``.
"""

from __future__ import annotations

import argparse

from cfql.commands._common import input_file, output_dir
from cfql.errors import InputError
from cfql.fileio import atomic_write_bytes
from cfql.policy import c_header, load_policy


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="export a policy file as a C header", description=__doc__)
    p.add_argument("--policy", required=True, help="policy file saved by `cfql learn`")
    p.add_argument("--format", required=True, choices=("c-header",))
    p.add_argument("--out", required=True, help="the header file to write")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    policy = load_policy(input_file(args.policy, "--policy"))
    out = Path(args.out)
    if out.is_dir():
        raise InputError(f"--out {out}: is a folder, expected the header file to write")
    output_dir(str(out.parent), "--out")
    atomic_write_bytes(out, c_header(policy).encode())
    print(f"export: {policy.agent} policy -> {out}")
    return 0
