"""Function costs, executed instruction mix and measured flop count from a callgrind
profile, for tools/bench.

    .venv/bin/python -m emlog_ins_tools.bench.mix CALLGRIND.out SAMPLES [BINARY] > mix.json

CALLGRIND.out must come from ``valgrind --tool=callgrind --compress-pos=no
--compress-strings=no`` (plain names and positions). Per function (all its inlined code
included, whatever source file that came from) it reports the self cost and the inclusive
cost (self + the inclusive cost of its calls), and the self cost split by source file (which
inlined code the instructions came from).

With BINARY (and a profile made with ``--dump-instr=yes`` of BINARY linked without PIE, so
that the profile's instruction addresses are the addresses objdump prints): Every executed instruction of BINARY is
classified by its mnemonic (objdump -d); instructions of other objects (libm's sin_cos,
libc's memcpy) are counted per object.

Flops are counted from the executed arithmetic instructions: scalar double add, sub, mul,
div, sqrt = 1 flop each, packed double (xmm) = 2, ymm = 4, zmm = 8, fused multiply-adds
twice that; min/max, comparisons, logic (negation, abs), moves, shuffles and conversions
are 0. Divisions and square roots are listed apart (their latency and throughput are 5-20
times an add's). Prints one JSON object with per-sample figures.
"""
import json
import os
import re
import subprocess
import sys
from collections import Counter

ARITH = {
    "add": 1, "sub": 1, "mul": 1, "div": 1, "sqrt": 1,
}


def flops_of(mnemonic, operands):
    m = mnemonic
    if m.startswith("v"):
        m = m[1:]
    fma = re.match(r"f(n?)m(add|sub)(\d{3})?(s|p)d$", m)
    if fma:
        lanes = 1 if fma.group(4) == "s" else lanes_of(operands)
        return 2 * lanes, m
    base = re.match(r"(add|sub|mul|div|sqrt)(s|p)d$", m)
    if base:
        lanes = 1 if base.group(2) == "s" else lanes_of(operands)
        return ARITH[base.group(1)] * lanes, m
    if re.match(r"h(add|sub)pd$", m):
        return lanes_of(operands), m
    return 0, m


def lanes_of(operands):
    if "zmm" in operands:
        return 8
    if "ymm" in operands:
        return 4
    return 2


def disassemble(binary):
    """{address: (mnemonic, operands)} of every instruction of BINARY."""
    text = subprocess.run(
        ["objdump", "-d", "--no-show-raw-insn", binary], capture_output=True, text=True,
        check=True,
    ).stdout
    table = {}
    for line in text.splitlines():
        m = re.match(r"^\s+([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if m:
            table[int(m.group(1), 16)] = (m.group(2), m.group(3))
    return table


def main():
    if len(sys.argv) not in (3, 4):
        raise SystemExit(__doc__)
    profile, samples = sys.argv[1], float(sys.argv[2])
    binary = sys.argv[3] if len(sys.argv) == 4 else None
    table = disassemble(binary) if binary else {}
    positions = ["line"]
    ob = ""
    fl = ""
    fi = ""
    fn = ""
    call_pending = False
    by_mnemonic = Counter()
    by_object = Counter()
    self_cost = Counter()
    call_cost = Counter()
    self_by_file = {}
    total = 0
    unknown = 0
    with open(profile) as f:
        for line in f:
            if line.startswith("positions:"):
                positions = line.split()[1:]
                continue
            if line.startswith("ob="):
                ob = line[3:].strip()
                continue
            if line.startswith("fl="):
                fl = line[3:].strip()
                fi = ""
                continue
            if line.startswith(("fi=", "fe=")):
                fi = line[3:].strip()
                continue
            if line.startswith("fn="):
                fn = line[3:].strip()
                fi = ""
                continue
            if line.startswith("calls="):
                call_pending = True
                continue
            if not line[:1] or not (line[0].isdigit() or line[0] in "+-*" or line.startswith("0x")):
                continue
            parts = line.split()
            if len(parts) <= len(positions):
                continue
            cost = int(parts[len(positions)])
            if call_pending:  # the inclusive cost of a call, not an instruction executed here
                call_pending = False
                call_cost[fn] += cost
                continue
            total += cost
            self_cost[fn] += cost
            src = fi or fl
            self_by_file.setdefault(fn, Counter())[src] += cost
            if not binary:
                continue
            if positions[0] != "instr":
                raise SystemExit("profile has no instruction addresses (--dump-instr=yes)")
            if ob and os.path.basename(ob) != os.path.basename(binary):
                by_object[os.path.basename(ob)] += cost
                continue
            addr = int(parts[0], 16)
            if addr in table:
                by_mnemonic[table[addr]] += cost
            else:
                unknown += cost
    inclusive = {k: self_cost[k] + call_cost[k] for k in set(self_cost) | set(call_cost)}
    functions = [
        {"function": k, "inclusive": v, "self": self_cost[k],
         "inclusive_per_sample": v / samples, "self_per_sample": self_cost[k] / samples}
        for k, v in sorted(inclusive.items(), key=lambda kv: -kv[1])[:30]
    ]
    top_self = [k for k, _ in self_cost.most_common(3)]
    by_file = {
        k: [{"file": f2, "self": c, "per_sample": c / samples}
            for f2, c in self_by_file[k].most_common(12)]
        for k in top_self
    }
    result = {
        "program": "bench_mix",
        "profile": profile,
        "samples": samples,
        "instructions": total,
        "instructions_per_sample_all": total / samples,
        "functions": functions,
        "self_by_file": by_file,
    }
    if not binary:
        print(json.dumps(result))
        return
    flops = 0
    divs = 0
    sqrts = 0
    mnemonics = Counter()
    for (m, ops), n in by_mnemonic.items():
        fl, name = flops_of(m, ops)
        flops += fl * n
        if re.match(r"v?div(s|p)d$", m):
            divs += n * (1 if m.endswith("sd") else lanes_of(ops))
        if re.match(r"v?sqrt(s|p)d$", m):
            sqrts += n * (1 if m.endswith("sd") else lanes_of(ops))
        mnemonics[m] += n
    own = sum(by_mnemonic.values())
    if own == 0:
        raise SystemExit(
            f"{profile}: no instruction of {os.path.basename(binary)} was collected: the "
            "profile's --toggle-collect pattern matched no function that ran"
        )
    print(
        json.dumps(
            dict(
                result,
                **{
                "instructions_per_sample": own / samples,
                "flops_per_sample": flops / samples,
                "divisions_per_sample": divs / samples,
                "square_roots_per_sample": sqrts / samples,
                "other_objects_instructions_per_sample": {
                    k: v / samples for k, v in by_object.most_common()
                },
                "unresolved_instructions": unknown,
                "top_mnemonics_per_sample": {
                    k: round(v / samples, 2) for k, v in mnemonics.most_common(25)
                },
                },
            )
        )
    )


if __name__ == "__main__":
    main()
