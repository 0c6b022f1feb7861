"""Open every DIR/dataset/*.parquet with pyarrow and pandas; check the columns and row count
equal the CSV twin's, and the numeric values agree.  python check_parquet.py DIR"""
import glob, os, sys
import pandas as pd, pyarrow.parquet as pq
d = os.path.join(sys.argv[1], "dataset")
files = sorted(glob.glob(os.path.join(d, "*.parquet")))
assert files, f"no parquet in {d}"
for p in files:
    t = pq.read_table(p)
    c = pd.read_csv(p[:-8] + ".csv", keep_default_na=False, na_values=[""])
    df = t.to_pandas()
    assert list(df.columns) == list(c.columns), (p, list(df.columns)[:5], list(c.columns)[:5])
    assert len(df) == len(c), (p, len(df), len(c))
    assert (df["trial"].values == c["trial"].astype(str).values).all(), p
    num = [k for k in df.columns if df[k].dtype.kind == "f"]
    diff = (df[num] - c[num].astype(float)).abs().max().max() if num else 0.0
    assert not diff > 0, (p, diff)
    print(f"{os.path.basename(p)}: {len(df)} rows, {len(df.columns)} columns, trials {df['trial'].nunique()}, max |parquet - csv| = {diff}")
print(f"{len(files)} tables OK")
