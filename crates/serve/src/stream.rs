//! A job's result as a response body read from the store one chunk at a time: at most two
//! chunks are in memory per answer, whatever the result's size.

use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};

use axum::body::{Body, Bytes};
use http_body::Frame;
use tokio::sync::mpsc;

use crate::jobs::Jobs;

/// The body: chunks from a task that reads them from the store as the client takes them.
struct Chunks(mpsc::Receiver<Result<Bytes, std::io::Error>>);

impl http_body::Body for Chunks {
    type Data = Bytes;
    type Error = std::io::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<Frame<Bytes>, Self::Error>>> {
        self.0.poll_recv(cx).map(|c| c.map(|r| r.map(Frame::data)))
    }
}

/// Job `id`'s result, starting with its chunk 0 `first` (already read).
pub fn result_body(jobs: Arc<Jobs>, id: i64, first: Vec<u8>) -> Body {
    let (tx, rx) = mpsc::channel(1);
    tokio::spawn(async move {
        if tx.send(Ok(Bytes::from(first))).await.is_err() {
            return;
        }
        for index in 1.. {
            let j = Arc::clone(&jobs);
            let chunk = tokio::task::spawn_blocking(move || j.result_chunk(id, index)).await;
            let next = match chunk {
                Ok(Ok(Some(c))) => Ok(Bytes::from(c)),
                Ok(Ok(None)) => return,
                // The job was removed while it was read, or the store failed: the body ends
                // short of its declared length, so the client sees a broken answer.
                Ok(Err(e)) => Err(std::io::Error::other(e.to_string())),
                Err(e) => Err(std::io::Error::other(e.to_string())),
            };
            let stop = next.is_err();
            if tx.send(next).await.is_err() || stop {
                return;
            }
        }
    });
    Body::new(Chunks(rx))
}
