#!/usr/bin/env python3
"""The benchmark experiment over a Dask cluster.

Every mission x method of the experiment (PCO, PCMCO and the rest, on each learner and budget)
is split into shards of the benchmark instances, one Dask task a shard and protocol; each worker
runs its shard through `agvplan.experiment` and sends the shard's run files back, so the workers
need no shared file system. The client writes them, merges each protocol (`agvplan.merge`) and
joins the protocols' tables (`agvplan.join_tables`). The runs, trade-off rows and tables are
byte-identical to one `agvplan experiment` (python/tests/test_dask.py checks it on a
LocalCluster of two workers).

    python experiment_dask.py                                   # a LocalCluster on this machine
    python experiment_dask.py --scheduler tcp://head:8786       # a running cluster
    python experiment_dask.py --protocol new-map --shards 40 --out-dir results
    python experiment_dask.py --worlds 5                        # one task a world -> worlds.md

With ``--worlds K`` it runs `agvplan experiment --worlds K` instead: one task a benchmark map
(`agvplan.experiment_world`), each sending back that world's trade-off rows; the client merges
them into ``worlds.md`` (`agvplan.merge_worlds`), byte-identical to the command's.

On a real cluster, each worker needs agvplan installed (`pip install .` from this repository)
and the input files at the paths given here (`--root`: a checkout of the repository at the same
path on every machine, or a shared file system). Start the scheduler with `dask scheduler` and
each worker with `dask worker tcp://head:8786 --nthreads 1` (agvplan's own thread pool uses the
machine's cores), or use dask-jobqueue's SLURMCluster in place of LocalCluster.
"""

import argparse
import pathlib
import sys
import tempfile

REPO = pathlib.Path(__file__).resolve().parents[2]
PROTOCOLS = ("new-map", "same-map")


def run_shard(protocol, index, count, root, graph, instances):
    """On a worker: one shard of one protocol; its files as {name: bytes}."""
    import agvplan

    root = pathlib.Path(root)
    with tempfile.TemporaryDirectory() as tmp:
        out = agvplan.experiment(
            protocol,
            shard=(index, count),
            graph=str(root / graph),
            instances=str(root / instances),
            models=str(root / "results"),
            out_dir=tmp,
            force=True,
        )
        files = [out["runs_file"], *out["written"]]
        return {pathlib.Path(f).name: pathlib.Path(f).read_bytes() for f in files}


def run_world(world, worlds, per_group, root, graph):
    """On a worker: one world of `--worlds`; its rows' file as (name, bytes)."""
    import agvplan

    root = pathlib.Path(root)
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(agvplan.experiment_world(
            world,
            worlds,
            per_group=per_group,
            graph=str(root / graph),
            models=str(root / "results"),
            out_dir=tmp,
            force=True,
        ))
        return path.name, path.read_bytes()


def write_worlds(client, args):
    """`--worlds K`: one task a world, then worlds.md in --out-dir."""
    import agvplan

    futures = [
        client.submit(run_world, k, args.worlds, args.worlds_per_group, args.root, args.graph, pure=False)
        for k in range(1, args.worlds + 1)
    ]
    folder = pathlib.Path(args.out_dir) / "worlds"
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for f in futures:
        name, data = f.result()
        path = folder / name
        if path.exists() and not args.force:
            sys.exit(f"{path} exists; pass --force to overwrite it")
        path.write_bytes(data)
        files.append(str(path))
    print("wrote", agvplan.merge_worlds(files, args.out_dir, force=args.force))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    parser.add_argument("--protocol", default="both", choices=("both", *PROTOCOLS))
    parser.add_argument("--shards", type=int, default=8, help="shards a protocol (default 8)")
    parser.add_argument("--root", default=str(REPO), help="the repository, as the workers see it")
    parser.add_argument("--graph", default="instances/jacksboro.json")
    parser.add_argument("--instances", default="instances/benchmarks/instances.json")
    parser.add_argument("--out-dir", default="results")
    parser.add_argument("--force", action="store_true", help="overwrite existing outputs")
    parser.add_argument("--worlds", type=int, help="run `--worlds K` instead, one task a world")
    parser.add_argument("--worlds-per-group", type=int, default=50, help="missions a weather group on each world")
    args = parser.parse_args(argv)

    import agvplan
    from dask.distributed import Client, LocalCluster

    protocols = PROTOCOLS if args.protocol == "both" else (args.protocol,)
    out_dir = pathlib.Path(args.out_dir)
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    if args.worlds:
        with client:
            write_worlds(client, args)
        return
    with client:
        futures = {
            (p, i): client.submit(
                run_shard, p, i, args.shards, args.root, args.graph, args.instances, pure=False
            )
            for p in protocols
            for i in range(1, args.shards + 1)
        }
        results = {key: f.result() for key, f in futures.items()}
    for p in protocols:
        folder = out_dir / p
        folder.mkdir(parents=True, exist_ok=True)
        runs = []
        for i in range(1, args.shards + 1):
            for name, data in results[(p, i)].items():
                path = folder / name
                if path.exists() and not args.force:
                    sys.exit(f"{path} exists; pass --force to overwrite it")
                path.write_bytes(data)
                if name.startswith("runs-shard-"):
                    runs.append(str(path))
        for f in agvplan.merge(runs, str(folder), force=args.force):
            print("wrote", f)
    # As `agvplan experiment` does after its protocols: their tables joined in --out-dir.
    for f in agvplan.join_tables(str(out_dir), force=args.force):
        print("wrote", f)


if __name__ == "__main__":
    main()
