import importlib
import sys

NAMES = ("estimator", "runs", "decode", "compare", "report", "rig", "demo", "firmware", "storage", "crashloss")


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in NAMES:
        print(f"usage: python -m station.bench {{{','.join(NAMES)}}} [options]", file=sys.stderr)
        return 2
    module = importlib.import_module(f"station.bench.{argv[0]}")
    return int(module.main(argv[1:]) or 0)


raise SystemExit(main(sys.argv[1:]))
