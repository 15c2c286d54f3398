#!/usr/bin/python3
"""Compare every dataset of two HDF5 files (state.h5, history.h5): bitwise by default, or to a
relative tolerance (--rtol). Attributes (case echo, times) are not compared. Exit 0 if equal,
1 with one line per difference otherwise. Run with Debian's /usr/bin/python3 (h5py, numpy)."""
import argparse
import sys

import h5py
import numpy as np


def datasets(f):
    out = {}
    f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--rtol", type=float, default=0.0, help="relative tolerance (of the largest |value|)")
    args = ap.parse_args()
    with h5py.File(args.a, "r") as fa, h5py.File(args.b, "r") as fb:
        da, db = datasets(fa), datasets(fb)
    bad = []
    for name in sorted(set(da) | set(db)):
        if name not in da or name not in db:
            bad.append(f"{name}: only in {'the first' if name in da else 'the second'} file")
            continue
        x, y = np.asarray(da[name]), np.asarray(db[name])
        if x.shape != y.shape:
            bad.append(f"{name}: shapes {x.shape} and {y.shape}")
            continue
        if args.rtol == 0.0:
            same = x.tobytes() == y.tobytes() or np.array_equal(x, y, equal_nan=x.dtype.kind == "f")
            if not same:
                bad.append(f"{name}: not bitwise equal (max |diff| {np.nanmax(np.abs(x - y)) if x.size else 0:.3e})")
        else:
            scale = max(np.nanmax(np.abs(x)) if x.size else 0.0, 1e-300)
            diff = np.nanmax(np.abs(x - y)) if x.size else 0.0
            if not diff <= args.rtol * scale:
                bad.append(f"{name}: max |diff| {diff:.3e} > {args.rtol:g} x {scale:.3e}")
    for b in bad:
        print(b)
    print(f"{len(da)} datasets compared, {len(bad)} differ" + (" (bitwise)" if args.rtol == 0 else f" (rtol {args.rtol:g})"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
