//! The shards of jobs in the PostgreSQL store ([`ShardStore`] for [`PgStore`]): a `shards`
//! table beside `jobs` (removed with its job by `ON DELETE CASCADE`). Shards are claimed with
//! `FOR UPDATE SKIP LOCKED` as jobs are; the merge is claimed on the job's row under the same
//! lock, so two runners that commit the last shards at once cannot both merge.

use std::time::Duration;

use postgres::types::Type;

use crate::error::StoreResult;
use crate::pg::PgStore;
use crate::sqlite::now_s;
use crate::store::{ShardRow, ShardStore, State};

fn i32_of(v: u32) -> i32 {
    i32::try_from(v).unwrap_or(i32::MAX)
}

fn u32_of(v: i32) -> u32 {
    u32::try_from(v).unwrap_or(0)
}

impl ShardStore for PgStore {
    fn insert_sharded(
        &self,
        kind: &str,
        config: &str,
        points: Option<usize>,
        shards: u32,
    ) -> StoreResult<i64> {
        let t = now_s();
        let points = points.map(|p| i64::try_from(p).unwrap_or(i64::MAX));
        let n = i32_of(shards.max(1));
        // One statement: the job and its shards appear together or not at all.
        let row = self.client()?.query_typed_one(
            "WITH j AS (INSERT INTO jobs (kind, config, points, state, total, created_s, updated_s)
                 VALUES ($1, $2, $3, 'queued', $4, $5, $5) RETURNING id),
             s AS (INSERT INTO shards (job, idx, count, state)
                 SELECT j.id, k, $4, 'queued' FROM j, generate_series(0, $4 - 1) AS k)
             SELECT id FROM j",
            &[
                (&kind, Type::TEXT),
                (&config, Type::TEXT),
                (&points, Type::INT8),
                (&n, Type::INT4),
                (&t, Type::FLOAT8),
            ],
        )?;
        Ok(row.try_get(0)?)
    }

    fn claim_shard(
        &self,
        job: Option<i64>,
        owner: &str,
        lease: Duration,
    ) -> StoreResult<Option<ShardRow>> {
        let t = now_s();
        let until = t + lease.as_secs_f64();
        let row = self.client()?.query_typed_opt(
            "WITH s AS (
                 UPDATE shards SET state = 'running', attempt = attempt + 1, owner = $1,
                     lease_until = $2
                 WHERE (job, idx) = (SELECT job, idx FROM shards WHERE state = 'queued'
                                     AND ($3::BIGINT IS NULL OR job = $3)
                                     ORDER BY job, idx LIMIT 1 FOR UPDATE SKIP LOCKED)
                 RETURNING job, idx, count, attempt),
             j AS (UPDATE jobs SET state = 'running', updated_s = $4 FROM s
                   WHERE jobs.id = s.job AND jobs.state = 'queued')
             SELECT s.job, s.idx, s.count, s.attempt, jobs.kind, jobs.config, jobs.points
             FROM s JOIN jobs ON jobs.id = s.job",
            &[
                (&owner, Type::TEXT),
                (&until, Type::FLOAT8),
                (&job, Type::INT8),
                (&t, Type::FLOAT8),
            ],
        )?;
        let Some(r) = row else {
            return Ok(None);
        };
        Ok(Some(ShardRow {
            job: r.try_get(0)?,
            index: u32_of(r.try_get(1)?),
            count: u32_of(r.try_get(2)?),
            attempt: u32_of(r.try_get(3)?),
            kind: r.try_get(4)?,
            config: r.try_get(5)?,
            points: r
                .try_get::<_, Option<i64>>(6)?
                .and_then(|p| usize::try_from(p).ok()),
        }))
    }

    fn heartbeat_shard(
        &self,
        job: i64,
        index: u32,
        attempt: u32,
        lease: Duration,
    ) -> StoreResult<bool> {
        let n = self.client()?.execute(
            "UPDATE shards SET lease_until = $4
             WHERE job = $1 AND idx = $2 AND attempt = $3 AND state = 'running'",
            &[
                &job,
                &i32_of(index),
                &i32_of(attempt),
                &(now_s() + lease.as_secs_f64()),
            ],
        )?;
        Ok(n == 1)
    }

    fn commit_shard(&self, job: i64, index: u32, attempt: u32, result: &str) -> StoreResult<bool> {
        let row = self.client()?.query_typed_one(
            "WITH c AS (
                 UPDATE shards SET state = 'succeeded', result = $4, owner = NULL,
                     lease_until = NULL
                 WHERE job = $1 AND idx = $2 AND attempt = $3 AND state = 'running'
                 RETURNING job),
             p AS (UPDATE jobs SET done = done + 1 FROM c WHERE jobs.id = c.job)
             SELECT count(*) FROM c",
            &[
                (&job, Type::INT8),
                (&i32_of(index), Type::INT4),
                (&i32_of(attempt), Type::INT4),
                (&result, Type::TEXT),
            ],
        )?;
        let n: i64 = row.try_get(0)?;
        Ok(n == 1)
    }

    fn requeue_shard(&self, job: i64, index: u32, attempt: u32) -> StoreResult<bool> {
        let n = self.client()?.execute(
            "UPDATE shards SET state = 'queued', owner = NULL, lease_until = NULL
             WHERE job = $1 AND idx = $2 AND attempt = $3 AND state = 'running'",
            &[&job, &i32_of(index), &i32_of(attempt)],
        )?;
        Ok(n == 1)
    }

    fn expire_shard_leases(&self, now: f64) -> StoreResult<usize> {
        let n = self.client()?.execute(
            "UPDATE shards SET state = 'queued', owner = NULL, lease_until = NULL
             WHERE state = 'running' AND lease_until < $1",
            &[&now],
        )?;
        Ok(usize::try_from(n).unwrap_or(usize::MAX))
    }

    fn requeue_running_shards(&self) -> StoreResult<usize> {
        // Other replicas may be running shards now: only the leases that ended are taken back.
        self.expire_shard_leases(now_s())
    }

    fn claim_merge(
        &self,
        job: Option<i64>,
        owner: &str,
        lease: Duration,
    ) -> StoreResult<Option<(i64, u32)>> {
        let t = now_s();
        let until = t + lease.as_secs_f64();
        // The conditions on the job's own row are checked again once its lock is held (a
        // runner that merged first has set its lease), and a row another runner is claiming
        // is skipped.
        let row = self.client()?.query_typed_opt(
            "UPDATE jobs SET state = 'running', attempt = attempt + 1, owner = $1,
                 lease_until = $2, updated_s = $3
             WHERE id = (SELECT j.id FROM jobs j
                         WHERE j.state IN ('queued', 'running')
                         AND ($4::BIGINT IS NULL OR j.id = $4)
                         AND (j.lease_until IS NULL OR j.lease_until < $3)
                         AND EXISTS (SELECT 1 FROM shards s WHERE s.job = j.id)
                         AND NOT EXISTS (SELECT 1 FROM shards s WHERE s.job = j.id
                                         AND s.state <> 'succeeded')
                         ORDER BY j.id LIMIT 1 FOR UPDATE SKIP LOCKED)
             AND state IN ('queued', 'running')
             AND (lease_until IS NULL OR lease_until < $3)
             RETURNING id, attempt",
            &[
                (&owner, Type::TEXT),
                (&until, Type::FLOAT8),
                (&t, Type::FLOAT8),
                (&job, Type::INT8),
            ],
        )?;
        row.map(|r| Ok((r.try_get(0)?, u32_of(r.try_get(1)?))))
            .transpose()
    }

    fn shard_result(&self, job: i64, index: u32) -> StoreResult<Option<String>> {
        let row = self.client()?.query_opt(
            "SELECT result FROM shards WHERE job = $1 AND idx = $2",
            &[&job, &i32_of(index)],
        )?;
        Ok(match row {
            Some(r) => r.try_get::<_, Option<String>>(0)?,
            None => None,
        })
    }

    fn end_sharded(&self, job: i64, to: State, error: Option<&str>) -> StoreResult<bool> {
        let row = self.client()?.query_typed_one(
            "WITH j AS (
                 UPDATE jobs SET state = $2, error = $3, updated_s = $4, owner = NULL,
                     lease_until = NULL
                 WHERE id = $1 AND state IN ('queued', 'running')
                 AND EXISTS (SELECT 1 FROM shards WHERE job = $1)
                 RETURNING id),
             s AS (UPDATE shards SET state = 'cancelled', owner = NULL, lease_until = NULL
                   FROM j WHERE shards.job = j.id AND shards.state IN ('queued', 'running'))
             SELECT count(*) FROM j",
            &[
                (&job, Type::INT8),
                (&to.as_str(), Type::TEXT),
                (&error, Type::TEXT),
                (&now_s(), Type::FLOAT8),
            ],
        )?;
        let n: i64 = row.try_get(0)?;
        Ok(n == 1)
    }

    fn drop_shard_results(&self, job: i64) -> StoreResult<usize> {
        let n = self.client()?.execute(
            "UPDATE shards SET result = NULL WHERE job = $1 AND result IS NOT NULL",
            &[&job],
        )?;
        Ok(usize::try_from(n).unwrap_or(usize::MAX))
    }
}
