//! The shards of jobs in the SQLite store ([`ShardStore`] for [`SqliteStore`]): a `shards`
//! table beside `jobs`, one row per shard, removed with its job.

use std::time::Duration;

use rusqlite::{params, OptionalExtension};

use crate::error::StoreResult;
use crate::sqlite::{now_s, SqliteStore};
use crate::store::{ShardRow, ShardStore, State};

fn to_u32(v: i64) -> u32 {
    u32::try_from(v).unwrap_or(u32::MAX)
}

impl ShardStore for SqliteStore {
    fn insert_sharded(
        &self,
        kind: &str,
        config: &str,
        points: Option<usize>,
        shards: u32,
    ) -> StoreResult<i64> {
        let c = self.conn();
        let tx = c.unchecked_transaction()?;
        let t = now_s();
        let points = points.map(|p| i64::try_from(p).unwrap_or(i64::MAX));
        tx.execute(
            "INSERT INTO jobs (kind, config, points, state, total, created_s, updated_s)
             VALUES (?1, ?2, ?3, 'queued', ?4, ?5, ?5)",
            params![kind, config, points, shards.max(1), t],
        )?;
        let id = tx.last_insert_rowid();
        {
            let mut st = tx.prepare_cached(
                "INSERT INTO shards (job, idx, count, state) VALUES (?1, ?2, ?3, 'queued')",
            )?;
            for k in 0..shards.max(1) {
                st.execute(params![id, k, shards.max(1)])?;
            }
        }
        tx.commit()?;
        Ok(id)
    }

    fn claim_shard(
        &self,
        job: Option<i64>,
        owner: &str,
        lease: Duration,
    ) -> StoreResult<Option<ShardRow>> {
        let c = self.conn();
        let tx = c.unchecked_transaction()?;
        let t = now_s();
        let claimed: Option<(i64, i64, i64, i64)> = tx
            .query_row(
                "UPDATE shards SET state = 'running', attempt = attempt + 1, owner = ?1,
                     lease_until = ?2
                 WHERE rowid = (SELECT rowid FROM shards WHERE state = 'queued'
                                AND (?3 IS NULL OR job = ?3) ORDER BY job, idx LIMIT 1)
                 RETURNING job, idx, count, attempt",
                params![owner, t + lease.as_secs_f64(), job],
                |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)),
            )
            .optional()?;
        let Some((job, index, count, attempt)) = claimed else {
            return Ok(None);
        };
        tx.execute(
            "UPDATE jobs SET state = 'running', updated_s = ?2 WHERE id = ?1 AND state = 'queued'",
            params![job, t],
        )?;
        let (kind, config, points): (String, String, Option<i64>) = tx.query_row(
            "SELECT kind, config, points FROM jobs WHERE id = ?1",
            [job],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
        )?;
        tx.commit()?;
        Ok(Some(ShardRow {
            job,
            index: to_u32(index),
            count: to_u32(count),
            attempt: to_u32(attempt),
            kind,
            config,
            points: points.and_then(|p| usize::try_from(p).ok()),
        }))
    }

    fn heartbeat_shard(
        &self,
        job: i64,
        index: u32,
        attempt: u32,
        lease: Duration,
    ) -> StoreResult<bool> {
        let n = self.conn().execute(
            "UPDATE shards SET lease_until = ?4
             WHERE job = ?1 AND idx = ?2 AND attempt = ?3 AND state = 'running'",
            params![job, index, attempt, now_s() + lease.as_secs_f64()],
        )?;
        Ok(n == 1)
    }

    fn commit_shard(&self, job: i64, index: u32, attempt: u32, result: &str) -> StoreResult<bool> {
        let c = self.conn();
        let tx = c.unchecked_transaction()?;
        let n = tx.execute(
            "UPDATE shards SET state = 'succeeded', result = ?4, owner = NULL, lease_until = NULL
             WHERE job = ?1 AND idx = ?2 AND attempt = ?3 AND state = 'running'",
            params![job, index, attempt, result],
        )?;
        if n == 1 {
            tx.execute("UPDATE jobs SET done = done + 1 WHERE id = ?1", [job])?;
        }
        tx.commit()?;
        Ok(n == 1)
    }

    fn requeue_shard(&self, job: i64, index: u32, attempt: u32) -> StoreResult<bool> {
        let n = self.conn().execute(
            "UPDATE shards SET state = 'queued', owner = NULL, lease_until = NULL
             WHERE job = ?1 AND idx = ?2 AND attempt = ?3 AND state = 'running'",
            params![job, index, attempt],
        )?;
        Ok(n == 1)
    }

    fn expire_shard_leases(&self, now: f64) -> StoreResult<usize> {
        Ok(self.conn().execute(
            "UPDATE shards SET state = 'queued', owner = NULL, lease_until = NULL
             WHERE state = 'running' AND lease_until < ?1",
            params![now],
        )?)
    }

    fn requeue_running_shards(&self) -> StoreResult<usize> {
        // One process owns the file: whatever ran belonged to the process that died.
        Ok(self.conn().execute(
            "UPDATE shards SET state = 'queued', owner = NULL, lease_until = NULL
             WHERE state = 'running'",
            [],
        )?)
    }

    fn claim_merge(
        &self,
        job: Option<i64>,
        owner: &str,
        lease: Duration,
    ) -> StoreResult<Option<(i64, u32)>> {
        let t = now_s();
        let got: Option<(i64, i64)> = self
            .conn()
            .query_row(
                "UPDATE jobs SET state = 'running', attempt = attempt + 1, owner = ?1,
                     lease_until = ?2, updated_s = ?3
                 WHERE id = (SELECT j.id FROM jobs j
                             WHERE j.state IN ('queued', 'running') AND (?4 IS NULL OR j.id = ?4)
                             AND (j.lease_until IS NULL OR j.lease_until < ?3)
                             AND EXISTS (SELECT 1 FROM shards s WHERE s.job = j.id)
                             AND NOT EXISTS (SELECT 1 FROM shards s WHERE s.job = j.id
                                             AND s.state <> 'succeeded')
                             ORDER BY j.id LIMIT 1)
                 RETURNING id, attempt",
                params![owner, t + lease.as_secs_f64(), t, job],
                |r| Ok((r.get(0)?, r.get(1)?)),
            )
            .optional()?;
        Ok(got.map(|(id, a)| (id, to_u32(a))))
    }

    fn shard_result(&self, job: i64, index: u32) -> StoreResult<Option<String>> {
        Ok(self
            .conn()
            .query_row(
                "SELECT result FROM shards WHERE job = ?1 AND idx = ?2",
                params![job, index],
                |r| r.get::<_, Option<String>>(0),
            )
            .optional()?
            .flatten())
    }

    fn end_sharded(&self, job: i64, to: State, error: Option<&str>) -> StoreResult<bool> {
        let c = self.conn();
        let tx = c.unchecked_transaction()?;
        let n = tx.execute(
            "UPDATE jobs SET state = ?2, error = ?3, updated_s = ?4, owner = NULL,
                 lease_until = NULL
             WHERE id = ?1 AND state IN ('queued', 'running')
             AND EXISTS (SELECT 1 FROM shards WHERE job = ?1)",
            params![job, to.as_str(), error, now_s()],
        )?;
        if n == 1 {
            tx.execute(
                "UPDATE shards SET state = 'cancelled', owner = NULL, lease_until = NULL
                 WHERE job = ?1 AND state IN ('queued', 'running')",
                [job],
            )?;
        }
        tx.commit()?;
        Ok(n == 1)
    }

    fn drop_shard_results(&self, job: i64) -> StoreResult<usize> {
        let c = self.conn();
        let n = c.execute(
            "UPDATE shards SET result = NULL WHERE job = ?1 AND result IS NOT NULL",
            [job],
        )?;
        if n > 0 {
            c.execute_batch("PRAGMA incremental_vacuum")?;
        }
        Ok(n)
    }
}
