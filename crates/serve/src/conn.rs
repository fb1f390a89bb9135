//! The listener: every connection counted against a limit, its first request head read by
//! this module within the header timeout and checked for size (so that a slow or oversized
//! head is answered with a problem, not dropped), then handed to hyper, which serves it and
//! the later requests of a keep-alive connection. A later request's head must come within the
//! same timeout (hyper closes the connection otherwise, which also ends an idle keep-alive
//! connection) and its request line is checked by the router (414 as a problem).

use std::io;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use axum::http::StatusCode;
use axum::Router;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use tokio::io::{AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::watch;

use crate::body::too_slow;
use crate::metrics::{ConnectionGuard, Metrics};
use crate::options::Limits;
use crate::problem::Problem;

/// Connections past the limit that are still answered 503 (each for at most two seconds);
/// beyond them a connection is closed unanswered.
const REFUSALS: usize = 64;

/// How long a refused client gets to read its answer before the connection is closed.
const LINGER: Duration = Duration::from_secs(1);

/// A stream that yields `head` (bytes already read) before the socket's.
struct Rewind {
    head: Vec<u8>,
    at: usize,
    inner: TcpStream,
}

impl AsyncRead for Rewind {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        if self.at < self.head.len() {
            let n = (self.head.len() - self.at).min(buf.remaining());
            let at = self.at;
            buf.put_slice(&self.head[at..at + n]);
            self.at += n;
            return Poll::Ready(Ok(()));
        }
        Pin::new(&mut self.inner).poll_read(cx, buf)
    }
}

impl AsyncWrite for Rewind {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.inner).poll_write(cx, buf)
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.inner).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.inner).poll_shutdown(cx)
    }
}

/// What reading a request head gave.
enum Head {
    /// The head, complete (and possibly the start of its body).
    Complete(Vec<u8>),
    /// The client closed the connection, or the server is stopping.
    Gone,
    /// Answer this problem and close.
    Refuse(Problem),
}

/// Reads a request head within the limits.
async fn read_head(s: &mut TcpStream, limits: &Limits, stop: &mut watch::Receiver<bool>) -> Head {
    let deadline = tokio::time::Instant::now() + limits.header_timeout;
    let mut buf = Vec::with_capacity(4096);
    let mut chunk = [0u8; 4096];
    loop {
        let n = tokio::select! {
            r = tokio::time::timeout_at(deadline, s.read(&mut chunk)) => match r {
                Err(_) => return Head::Refuse(too_slow("request head", limits.header_timeout)),
                Ok(Err(_) | Ok(0)) => return Head::Gone,
                Ok(Ok(n)) => n,
            },
            _ = stop.wait_for(|s| *s) => return Head::Gone,
        };
        buf.extend_from_slice(&chunk[..n]);
        let line = buf.iter().position(|&b| b == b'\n');
        if line.unwrap_or(buf.len()) > limits.max_uri_bytes {
            return Head::Refuse(Problem::new(
                StatusCode::URI_TOO_LONG,
                "uri-too-long",
                "URI too long",
                format!(
                    "the request line is longer than {} bytes",
                    limits.max_uri_bytes
                ),
            ));
        }
        if let Some(end) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
            if end + 4 > limits.max_head_bytes {
                break;
            }
            return Head::Complete(buf);
        }
        if buf.len() > limits.max_head_bytes {
            break;
        }
    }
    Head::Refuse(Problem::new(
        StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
        "headers-too-large",
        "Request headers too large",
        format!(
            "the request head is larger than {} bytes",
            limits.max_head_bytes
        ),
    ))
}

/// Writes `p` as a whole HTTP/1.1 answer and closes, reading (and dropping) what the client
/// still sends for a moment so that it sees the answer rather than a reset.
async fn refuse(mut s: TcpStream, p: Problem, metrics: &Metrics) {
    let status = p.status_code();
    metrics.observe("-", "connection", status.as_u16(), 0.0);
    let body = serde_json::to_string(&p).unwrap_or_default();
    let mut head = format!(
        "HTTP/1.1 {} {}\r\ncontent-type: application/problem+json\r\ncontent-length: {}\r\n\
         connection: close\r\n",
        status.as_u16(),
        status.canonical_reason().unwrap_or("Error"),
        body.len()
    );
    if let Some(r) = p.retry_after {
        head.push_str(&format!("retry-after: {r}\r\n"));
    }
    head.push_str("\r\n");
    let answer = [head.as_bytes(), body.as_bytes()].concat();
    let write = async {
        s.write_all(&answer).await?;
        s.shutdown().await?;
        let mut sink = [0u8; 4096];
        let until = Instant::now() + LINGER;
        let mut left = 1usize << 20;
        while Instant::now() < until && left > 0 {
            match s.read(&mut sink).await? {
                0 => break,
                n => left = left.saturating_sub(n),
            }
        }
        Ok::<(), io::Error>(())
    };
    let _ = tokio::time::timeout(LINGER * 2, write).await;
}

/// Serves one connection: its first head, then its requests through hyper.
async fn connection(
    mut s: TcpStream,
    router: Router,
    limits: Limits,
    metrics: Arc<Metrics>,
    _open: ConnectionGuard,
    mut stop: watch::Receiver<bool>,
) {
    let head = match read_head(&mut s, &limits, &mut stop).await {
        Head::Complete(h) => h,
        Head::Gone => return,
        Head::Refuse(p) => return refuse(s, p, &metrics).await,
    };
    let io = TokioIo::new(Rewind {
        head,
        at: 0,
        inner: s,
    });
    let conn = hyper::server::conn::http1::Builder::new()
        .timer(TokioTimer::new())
        .header_read_timeout(limits.header_timeout)
        .serve_connection(io, TowerToHyperService::new(router));
    let _ = conn.await;
}

/// Accepts connections until `stop` turns true, each served on its own task; past
/// `max_connections` open ones a connection is answered 503 and closed.
pub async fn accept(
    listener: TcpListener,
    router: Router,
    limits: Limits,
    metrics: Arc<Metrics>,
    mut stop: watch::Receiver<bool>,
) {
    loop {
        let accepted = tokio::select! {
            a = listener.accept() => a,
            _ = stop.wait_for(|s| *s) => return,
        };
        let Ok((s, _)) = accepted else {
            // Out of file descriptors or a connection reset before it was taken: wait a
            // moment rather than spin.
            tokio::time::sleep(Duration::from_millis(10)).await;
            continue;
        };
        let _ = s.set_nodelay(true);
        let open = metrics.connections();
        if open >= limits.max_connections + REFUSALS {
            // Even the answers that refuse are at their limit: close at once.
            drop(s);
            continue;
        }
        if open >= limits.max_connections {
            let guard = metrics.connection();
            let m = Arc::clone(&metrics);
            let mut p = Problem::new(
                StatusCode::SERVICE_UNAVAILABLE,
                "too-many-connections",
                "Too many connections",
                format!(
                    "the server holds its limit of {} connections; retry later",
                    limits.max_connections
                ),
            );
            p.retry_after = Some(1);
            tokio::spawn(async move {
                refuse(s, p, &m).await;
                drop(guard);
            });
            continue;
        }
        let open = metrics.connection();
        tokio::spawn(connection(
            s,
            router.clone(),
            limits,
            Arc::clone(&metrics),
            open,
            stop.clone(),
        ));
    }
}
