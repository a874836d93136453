#!/usr/bin/env python3
"""Compares the machine code of one pair kernel in two builds of a grains-core binary.

Usage: kernel_diff.py BUILD_A BUILD_B [KERNEL]

KERNEL is the kernel's type as `nm -C` prints it (default: the dilute scene's frictionless,
cohesionless `Pair<Lsd, (), ()>`). Both binaries must be built with
`RUSTFLAGS="-C symbol-mangling-version=v0"` so that the symbols name the generic arguments.
For every function of that kernel present in both, the instructions are compared with
addresses and symbol offsets blanked; the calls each makes are listed by name.

Exit status 1 when the pair loop (`sum_chunk`) differs between the builds or when any function
of the kernel calls a cohesion law (van der Waals well): the proof that a scene without the
effect runs the same code whether or not the build contains the effect.
"""
import re
import subprocess
import sys

DEFAULT = "Pair<grains_core::effects::lsd::Lsd, (), ()>"
# A function of the law itself (a generic helper merged with a cohesive kernel's copy of it may
# carry that kernel's name alone, so names that merely mention a well do not count).
COHESION = re.compile(r"^<grains_core::effects::vdw_well::|^grains_core::effects::vdw_well::")


def symbols(binary, key):
    """Address and size of the text symbols whose demangled name contains `key`, and every
    demangled name at each address (the compiler merges functions whose code is the same, so
    one address may carry the names of several instantiations)."""
    dem = subprocess.run(["nm", "-C", "-S", "--defined-only", binary], capture_output=True, text=True, check=True).stdout
    at, found = {}, {}
    for d in dem.splitlines():
        dp = d.split(" ", 3)
        if len(dp) == 4 and dp[2] in "tT":
            start, size = int(dp[0], 16), int(dp[1], 16)
            at.setdefault(start, set()).add(dp[3])
            if key in dp[3]:
                found[dp[3]] = (start, size)
    return found, at


def body(binary, span, at):
    """Normalised instructions of the function at `span` (start, size), and the functions it
    calls: per call, every name of its address."""
    start, size = span
    out = subprocess.run(
        ["objdump", "-d", "--no-show-raw-insn", f"--start-address={start:#x}",
         f"--stop-address={start + size:#x}", binary],
        capture_output=True, text=True, check=True,
    ).stdout
    ins, calls = [], set()
    for line in out.splitlines():
        m = re.match(r"^\s+[0-9a-f]+:\s+(.*)$", line)
        if not m:
            continue
        t = m.group(1)
        c = re.match(r"call\s+([0-9a-f]+) <", t)
        if c:
            names = at.get(int(c.group(1), 16), {c.group(1)})
            calls.add(min(names, key=len))
            if any(COHESION.search(n) for n in names):
                calls.add("COHESIVE " + min(names, key=len))
        t = re.sub(r"<[^>]*>", "<>", t)
        t = re.sub(r"0x[0-9a-f]+", "X", t)
        t = re.sub(r"\b[0-9a-f]{5,}\b", "X", t)
        ins.append(t.strip())
    return ins, calls


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    a, b = sys.argv[1], sys.argv[2]
    key = sys.argv[3] if len(sys.argv) > 3 else DEFAULT
    (sa, na), (sb, nb) = symbols(a, key), symbols(b, key)
    common = sorted(set(sa) & set(sb))
    print(f"{key}: {len(sa)} functions in A, {len(sb)} in B, {len(common)} in both")
    if not common:
        sys.exit("no function of the kernel in both builds (built with v0 symbol mangling?)")
    cohesion_free, loop_same, same, compared = True, True, 0, 0
    if not any(n.endswith("::sum_chunk") for n in common):
        sys.exit("the pair loop (sum_chunk) is not in both builds")
    for name in common:
        (ia, ca), (ib, cb) = body(a, sa[name], na), body(b, sb[name], nb)
        compared += len(ia)
        cohesive = sorted(c for c in ca | cb if c.startswith("COHESIVE "))
        if cohesive:
            cohesion_free = False
            print(f"CALLS A COHESION LAW: {name[:160]}: {cohesive[:3]}")
        if ia == ib:
            same += 1
            continue
        short = name if len(name) < 160 else name[:80] + " ... " + name[-75:]
        print(f"differs ({len(ia)} against {len(ib)} instructions): {short}")
        extra = sorted(ca ^ cb)
        for c in extra:
            print(f"    called in {'A' if c in ca else 'B'} only: {c[:150]}")
        if name.endswith("::sum_chunk"):
            loop_same = False
    print(f"identical: {same} of {len(common)} ({compared} instructions in A); the pair loop "
          f"{'identical' if loop_same else 'DIFFERS'}; a call to a cohesion law: "
          f"{'none' if cohesion_free else 'FOUND'}")
    for n in sorted(set(sa) ^ set(sb)):
        print(f"only in {'A' if n in sa else 'B'}: {n[:150]}")
    sys.exit(0 if loop_same and cohesion_free else 1)


if __name__ == "__main__":
    main()
