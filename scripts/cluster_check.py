#!/usr/bin/env python3
"""Checks of replicas of `tether-opt serve` sharing one PostgreSQL store, run by
scripts/test-cluster.sh (which starts the database and the replicas). Standard library only.

    cluster_check.py round-robin URL...          300 mixed jobs posted round-robin
    cluster_check.py submit URL CONFIG           posts one dispersion job, prints its id
    cluster_check.py wait-running URL ID         until the job runs with some progress
    cluster_check.py wait-shards URL ID MIN      until a job of at least MIN shards has some
                                                 but not all of them done
    cluster_check.py wait-result URL ID OUT [S]  until it succeeds (within S s, default 300);
                                                 its result to OUT
    cluster_check.py outage-submit URL N OUT     posts N jobs, their ids to OUT
    cluster_check.py expect-503 URL              POST and readyz answer 503 + Retry-After
    cluster_check.py wait-all URL IDS            every id in file IDS succeeds
    cluster_check.py busy-replicas URL...        the numbers (from 1) of the busy replicas
    cluster_check.py metric URL... NAME          the sum of a metric over replicas

Bounded: every wait has a deadline, and every request a timeout.
"""

import json
import sys
import time
import urllib.error
import urllib.request

TIMEOUT = 10


def request(method, url, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method=method)
    if data is not None:
        req.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(req, timeout=TIMEOUT) as r:
            return r.status, dict(r.headers), r.read()
    except urllib.error.HTTPError as e:
        return e.code, dict(e.headers), e.read()


def post_job(base, kind, config, points=None):
    body = {"kind": kind, "config": config}
    if points is not None:
        body["points"] = points
    status, _, text = request("POST", base + "/v1/jobs", body)
    if status != 202:
        raise SystemExit(f"POST {base}/v1/jobs: {status} {text[:300]!r}")
    return json.loads(text)["id"]


def job(base, id_):
    status, _, text = request("GET", f"{base}/v1/jobs/{id_}")
    if status != 200:
        raise SystemExit(f"GET {base}/v1/jobs/{id_}: {status} {text[:300]!r}")
    return json.loads(text)


def result(base, id_):
    status, _, text = request("GET", f"{base}/v1/jobs/{id_}/result")
    if status != 200:
        raise SystemExit(f"GET {base}/v1/jobs/{id_}/result: {status}")
    return text


def wait_final(base, ids, deadline_s):
    """Polls until every job is final; their views."""
    end = time.monotonic() + deadline_s
    views = {}
    pending = list(ids)
    while pending:
        if time.monotonic() > end:
            raise SystemExit(f"{len(pending)} job(s) unfinished after {deadline_s} s: {pending[:10]}")
        still = []
        for i in pending:
            try:
                v = job(base, i)
            except (SystemExit, OSError):
                still.append(i)
                continue
            if v["state"] in ("succeeded", "failed", "cancelled"):
                views[i] = v
            else:
                still.append(i)
        pending = still
        if pending:
            time.sleep(0.5)
    return views


def metric(bases, name):
    total = 0.0
    for b in bases:
        _, _, text = request("GET", b + "/metrics")
        for line in text.decode().splitlines():
            if line.startswith(name + " "):
                total += float(line.split()[1])
    return total


def round_robin(bases):
    """300 jobs of four kinds, posted to the replicas in turn: all succeed, each was claimed
    once (claims = 300, reruns = 0), every replica answers the same for every job, and jobs
    of one config have one result."""
    kinds = [
        ("solve", lambda i: {"optimise": {"terms": 4 + i % 3}}),
        ("simulate", lambda i: {"system": {"duration_s": 20.0 + (i // 4) % 2}}),
        ("verify", lambda i: {"law": {"family": "odd_cosine", "coefficients": [1.0]}}),
        ("dispersion", lambda i: {"dispersion": {"samples": 8, "seed": 1 + i % 5}}),
    ]
    claims_before = metric(bases, "tether_claims_total")
    posted = []
    for i in range(300):
        kind, cfg = kinds[i % len(kinds)]
        config = cfg(i)
        posted.append((post_job(bases[i % len(bases)], kind, config), kind, json.dumps(config, sort_keys=True)))
    views = wait_final(bases[0], [p[0] for p in posted], 180)
    bad = [(i, v["state"], v.get("error")) for i, v in views.items() if v["state"] != "succeeded"]
    if bad:
        raise SystemExit(f"jobs that did not succeed: {bad[:5]}")
    by_config = {}
    for id_, kind, config in posted:
        seen = [job(b, id_) for b in bases]
        for s in seen[1:]:
            if {k: s[k] for k in ("state", "progress", "result_bytes", "updated_s")} != {
                k: seen[0][k] for k in ("state", "progress", "result_bytes", "updated_s")
            }:
                raise SystemExit(f"job {id_}: replicas disagree: {seen}")
        text = result(bases[id_ % len(bases)], id_)
        if text != result(bases[(id_ + 1) % len(bases)], id_):
            raise SystemExit(f"job {id_}: replicas serve different results")
        if len(text) != seen[0]["result_bytes"]:
            raise SystemExit(f"job {id_}: {len(text)} bytes, view says {seen[0]['result_bytes']}")
        # A result names its job (`job-ID`, as the CLI names its file): the rest is the same
        # for every job of one config.
        text = text.replace(f'"job-{id_}"'.encode(), b'"job"')
        first = by_config.setdefault((kind, config), text)
        if first != text:
            raise SystemExit(f"job {id_}: another result than an earlier job of the same config")
    claims = metric(bases, "tether_claims_total") - claims_before
    reruns = metric(bases, "tether_reruns_total")
    if claims != 300 or reruns != 0:
        raise SystemExit(f"claims {claims} (want 300), reruns {reruns} (want 0)")
    per = [metric([b], "tether_claims_total") for b in bases]
    print(f"round-robin: 300 jobs succeeded, claimed once each (claims per replica {per}), "
          f"{len(by_config)} distinct configs, every GET equal on {len(bases)} replicas")


def main():
    cmd, args = sys.argv[1], sys.argv[2:]
    if cmd == "round-robin":
        round_robin(args)
    elif cmd == "submit":
        with open(args[1]) as f:
            config = json.load(f)
        print(post_job(args[0], "dispersion", config))
    elif cmd == "wait-running":
        end = time.monotonic() + 60
        while time.monotonic() < end:
            v = job(args[0], args[1])
            if v["state"] == "running" and v["progress"]["done"] > 0:
                print(f"job {args[1]} running: {v['progress']}")
                return
            time.sleep(0.2)
        raise SystemExit(f"job {args[1]} did not start running with progress")
    elif cmd == "wait-shards":
        end = time.monotonic() + 600
        while time.monotonic() < end:
            v = job(args[0], args[1])
            done, total = v["progress"]["done"], v["progress"]["total"]
            if v["state"] != "running" and v["state"] != "queued":
                raise SystemExit(f"job {args[1]} ended before the kill: {v}")
            if total >= int(args[2]) and 0 < done < total:
                print(f"job {args[1]} running: {done} of {total} shards done")
                return
            time.sleep(0.2)
        raise SystemExit(f"job {args[1]} did not reach some but not all shards done")
    elif cmd == "wait-result":
        within = float(args[3]) if len(args) > 3 else 300
        v = wait_final(args[0], [int(args[1])], within)[int(args[1])]
        if v["state"] != "succeeded":
            raise SystemExit(f"job {args[1]}: {v}")
        with open(args[2], "wb") as f:
            f.write(result(args[0], args[1]))
    elif cmd == "outage-submit":
        ids = [post_job(args[0], "solve", {"optimise": {"terms": 4 + i % 3}}) for i in range(int(args[1]))]
        with open(args[2], "w") as f:
            json.dump(ids, f)
    elif cmd == "expect-503":
        status, headers, text = request("POST", args[0] + "/v1/jobs", {"kind": "solve", "config": {}})
        retry = {k.lower(): v for k, v in headers.items()}.get("retry-after")
        if status != 503 or not retry:
            raise SystemExit(f"POST during the outage: {status}, Retry-After {retry}: {text[:200]!r}")
        status, _, _ = request("GET", args[0] + "/readyz")
        if status != 503:
            raise SystemExit(f"readyz during the outage: {status}")
        print(f"outage: POST 503 with Retry-After {retry}, readyz 503")
    elif cmd == "wait-all":
        with open(args[1]) as f:
            ids = json.load(f)
        views = wait_final(args[0], ids, 180)
        bad = [i for i, v in views.items() if v["state"] != "succeeded"]
        if bad:
            raise SystemExit(f"jobs that did not succeed after the outage: {bad}")
        status, _, _ = request("GET", args[0] + "/readyz")
        if status != 200:
            raise SystemExit(f"readyz after the outage: {status}")
        print(f"outage: all {len(ids)} jobs accepted before it succeeded, readyz 200 again")
    elif cmd == "busy-replicas":
        print(" ".join(str(i + 1) for i, b in enumerate(args) if metric([b], "tether_workers_busy") > 0))
    elif cmd == "metric":
        print(metric(args[:-1], args[-1]))
    else:
        raise SystemExit(f"unknown command {cmd}")


if __name__ == "__main__":
    main()
