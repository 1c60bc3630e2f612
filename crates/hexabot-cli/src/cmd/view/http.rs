//! A small HTTP/1.1 server on `std::net` for the view's GET routes, built to stay up
//! whatever its clients do.
//!
//! One thread per open connection, at most [`Limits::max_connections`] of them (small
//! stacks); a connection past the cap is answered 503 by one refusing thread and closed.
//! Each connection reads one request head at a time into a buffer that never grows past
//! [`Limits::max_head`]: a request line longer than [`Limits::max_line`] is refused (414)
//! as soon as that many bytes arrived without a line end, a longer head 431, so no flood is
//! buffered whole. The next request is read only once the previous answer was written, so
//! a client that pipelines requests and never reads its answers costs one thread and one
//! head buffer until the write deadline closes it. Every wait has a deadline: an idle
//! connection is closed after [`Limits::idle`], a head must arrive whole within
//! [`Limits::head`] of its first byte, an answer be written within [`Limits::write`].
//! The handler runs on its own thread, at most [`Limits::max_computations`] at once (the
//! next wait for a place): a panic is caught (500) and a handler still running after
//! [`Limits::budget`] is answered 503 (its thread keeps its place until it ends). An accept failure (the
//! descriptor limit, EMFILE) is logged on stderr and retried: the server never ends
//! silently.

use std::io::{self, Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// The policy sent with every answer: scripts and styles from the server only (inline
/// styles allowed: three.js and the sliders set `style`), images also from data and blob
/// URLs (screenshots), nothing else; no plugins, no `<base>`, no framing.
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; \
     img-src 'self' data: blob:; object-src 'none'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

/// An answer: status, content type, body.
#[derive(Debug)]
pub struct Reply {
    /// HTTP status code.
    pub status: u16,
    /// `Content-Type` header value.
    pub content_type: &'static str,
    /// Body bytes.
    pub body: std::borrow::Cow<'static, [u8]>,
    /// A stream of server-sent events instead of a body (the live view): the head is
    /// written without a length and each frame as an event, until the client closes or
    /// stops reading ([`STREAM_WRITE`]).
    pub stream: Option<super::feed::Subscription>,
    /// The methods the path serves, sent as `Allow` with a 405 answer.
    pub allow: Option<&'static str>,
}

/// What a request asked, as the handler sees it.
#[derive(Debug, Clone)]
pub struct Request {
    /// `GET`, `POST`, … as sent.
    pub method: String,
    /// The raw request target (path and query).
    pub target: String,
    /// The `Host` header, if any.
    pub host: Option<String>,
    /// The `X-Hexabot` header, if any: a header that a page of another origin cannot send
    /// without a preflight this server never grants, required by the routes that change
    /// state.
    pub x_hexabot: Option<String>,
}

/// The server's bounds (counts, bytes, times).
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Connections open at once; the next ones are answered 503 and closed.
    pub max_connections: usize,
    /// Handlers running at once (overdue ones included); the next requests wait for a
    /// place, up to the budget (then 503).
    pub max_computations: usize,
    /// Longest request line, bytes (method, target, version): longer is 414.
    pub max_line: usize,
    /// Longest request head (line and headers), bytes: longer is 431.
    pub max_head: usize,
    /// Longest request body read and discarded (a GET server has no use for one), bytes:
    /// longer is 413.
    pub max_body: usize,
    /// How long an open connection may wait for its next request's first byte.
    pub idle: Duration,
    /// How long a request head (and its body) may take from its first byte.
    pub head: Duration,
    /// How long one answer may take to write.
    pub write: Duration,
    /// How long a handler may run before its request is answered 503.
    pub budget: Duration,
}

/// The view's bounds. 512 connections: a page opens a handful; a thread of 128 KiB
/// stack (a few KiB touched) and a head buffer each. A request line of the longest target
/// the routes accept (`server::MAX_TARGET`, 2 KiB) plus the method and version; 8 KiB of
/// head (a browser sends about 1 KiB). Times: a browser keeps a connection idle for
/// seconds between slider moves and reconnects when it was closed; the slowest route
/// answers in milliseconds.
pub const LIMITS: Limits = Limits {
    max_connections: 512,
    max_computations: 64,
    max_line: 2048 + 64,
    max_head: 8 * 1024,
    max_body: 16 * 1024,
    idle: Duration::from_secs(5),
    head: Duration::from_secs(5),
    write: Duration::from_secs(10),
    budget: Duration::from_secs(10),
};

/// Stack of a connection thread: it parses heads and writes answers (the handler runs on
/// its own thread with the default stack).
const CONNECTION_STACK: usize = 128 * 1024;
/// Connections past the cap waiting for their 503.
const REFUSAL_QUEUE: usize = 64;
/// Closing after an answer: how long unread input is drained so the answer is not lost
/// to a reset, and how much of it at most.
const LINGER: Duration = Duration::from_millis(500);
const LINGER_BYTES: usize = 64 * 1024;
/// How long one event of a stream may take to write: a client that stops reading is
/// dropped once its socket buffer is full and this passes (the feed never waits on it).
pub const STREAM_WRITE: Duration = Duration::from_secs(2);
/// A stream with no new frame for this long sends a comment line, so a closed client is
/// noticed.
const STREAM_HEARTBEAT: Duration = Duration::from_secs(1);
/// Bytes read from a socket at a time.
const READ_CHUNK: usize = 4096;
/// Between two failed accepts: long enough not to spin at the descriptor limit, short
/// enough to resume promptly once descriptors are free.
const ACCEPT_BACKOFF: Duration = Duration::from_millis(50);
/// At most one accept failure logged per this interval (with the count since the last).
const ACCEPT_LOG_INTERVAL: Duration = Duration::from_secs(10);

/// The handler: a pure function of the request.
pub type Handler = dyn Fn(&Request) -> Reply + Send + Sync + 'static;

/// Serve `listener` forever with `handler` within `limits`. Returns only on a failure
/// that leaves no way to serve (never: accept failures are logged and retried).
pub fn serve(listener: TcpListener, handler: Arc<Handler>, limits: Limits) -> io::Error {
    let shared = Arc::new(Shared {
        handler,
        limits,
        connections: Arc::new(AtomicUsize::new(0)),
        computations: Places::new(limits.max_computations),
    });
    widen_backlog(&listener);
    let (refuse, refused) = mpsc::sync_channel::<TcpStream>(REFUSAL_QUEUE);
    let refuser = std::thread::Builder::new()
        .name("hexabot-view-refuse".into())
        .stack_size(CONNECTION_STACK)
        .spawn(move || refuse_all(refused, limits.max_connections));
    if let Err(e) = refuser {
        return e;
    }
    let mut failures = AcceptFailures::default();
    loop {
        let stream = match listener.accept() {
            Ok((stream, _)) => stream,
            Err(e) => {
                failures.log(&e);
                std::thread::sleep(ACCEPT_BACKOFF);
                continue;
            }
        };
        if shared.connections.fetch_add(1, Ordering::SeqCst) >= limits.max_connections {
            shared.connections.fetch_sub(1, Ordering::SeqCst);
            let _ = refuse.try_send(stream); // a full queue: just close
            continue;
        }
        let slot = Slot(shared.connections.clone());
        let shared = shared.clone();
        let spawned = std::thread::Builder::new()
            .name("hexabot-view-conn".into())
            .stack_size(CONNECTION_STACK)
            .spawn(move || {
                let _slot = slot;
                serve_connection(stream, &shared);
            });
        if let Err(e) = spawned {
            failures.log(&e);
        }
    }
}

/// Answer 503 to each connection past the cap. Never waits on a client: the answer fits
/// a fresh socket's buffer, and a refused connection is closed [`LINGER`] after its
/// answer (meanwhile kept open so that its unread request does not reset the answer).
fn refuse_all(refused: mpsc::Receiver<TcpStream>, max_connections: usize) {
    let reply = error_reply(
        503,
        "busy",
        &format!("the server has {max_connections} connections open, its limit; retry shortly"),
    );
    let mut closing: std::collections::VecDeque<(Instant, TcpStream)> = std::collections::VecDeque::new();
    loop {
        match refused.recv_timeout(LINGER / 4) {
            Ok(stream) => {
                let _ = stream.set_nonblocking(true);
                let _ = write_reply(&stream, &reply, false, Instant::now() + LINGER / 4);
                let _ = stream.shutdown(Shutdown::Write);
                closing.push_back((Instant::now() + LINGER, stream));
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => return,
        }
        let now = Instant::now();
        while closing
            .front()
            .is_some_and(|(until, _)| *until <= now || closing.len() > 4 * REFUSAL_QUEUE)
        {
            if let Some((_, mut stream)) = closing.pop_front() {
                let mut sink = [0u8; READ_CHUNK];
                // Drop what was sent (at most LINGER_BYTES), then close.
                for _ in 0..LINGER_BYTES / READ_CHUNK {
                    if !matches!(stream.read(&mut sink), Ok(n) if n > 0) {
                        break;
                    }
                }
            }
        }
    }
}

/// A listen queue long enough for a burst of connections (hundreds of clients starting at
/// once would otherwise wait for SYN retries, 1 s and more); the kernel caps it.
fn widen_backlog(listener: &TcpListener) {
    #[cfg(unix)]
    {
        use std::os::fd::AsRawFd;
        // SAFETY: listen(2) on the listener's own open socket; a failure leaves the
        // previous backlog.
        unsafe {
            libc::listen(listener.as_raw_fd(), LISTEN_BACKLOG);
        }
    }
    #[cfg(not(unix))]
    let _ = listener;
}

/// The listen queue asked for (Linux caps it at net.core.somaxconn).
const LISTEN_BACKLOG: i32 = 1024;

/// What every connection thread shares.
struct Shared {
    handler: Arc<Handler>,
    limits: Limits,
    connections: Arc<AtomicUsize>,
    computations: Arc<Places>,
}

/// One place in a count, given back when dropped.
struct Slot(Arc<AtomicUsize>);

impl Drop for Slot {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Rate-limited log of accept (or thread) failures on stderr.
#[derive(Default)]
struct AcceptFailures {
    last: Option<Instant>,
    unlogged: u64,
}

impl AcceptFailures {
    fn log(&mut self, e: &io::Error) {
        let now = Instant::now();
        if self.last.is_some_and(|t| now - t < ACCEPT_LOG_INTERVAL) {
            self.unlogged += 1;
            return;
        }
        let hint = if e.raw_os_error() == Some(EMFILE) || e.raw_os_error() == Some(ENFILE) {
            " (the open-file limit: close connections or raise `ulimit -n`)"
        } else {
            ""
        };
        let more = match self.unlogged {
            0 => String::new(),
            n => format!(" ({n} more since the last message)"),
        };
        crate::stderr::noteln!("hexabot view: cannot take a connection: {e}{hint}{more}; still serving");
        self.last = Some(now);
        self.unlogged = 0;
    }
}

/// errno values of "too many open files" (process, system), the same on Linux and macOS.
const EMFILE: i32 = 24;
const ENFILE: i32 = 23;

/// Why a connection stops reading requests.
enum Stop {
    /// The peer closed, went idle too long, or the socket failed: close quietly.
    Quiet,
    /// Answer this and close.
    Refuse(Reply),
}

/// Serve the requests of one connection in order, until it closes, idles or misbehaves.
fn serve_connection(mut stream: TcpStream, shared: &Shared) {
    let limits = &shared.limits;
    let _ = stream.set_nodelay(true);
    let mut pending: Vec<u8> = Vec::with_capacity(READ_CHUNK);
    loop {
        let (head_len, started) = match read_head(&mut stream, &mut pending, limits) {
            Ok(h) => h,
            Err(Stop::Quiet) => return,
            Err(Stop::Refuse(reply)) => {
                let _ = write_reply(&stream, &reply, false, Instant::now() + limits.write);
                return linger_close(stream);
            }
        };
        let head = parse_head(&pending[..head_len]);
        pending.drain(..head_len);
        let head = match head {
            Ok(h) => h,
            Err(reply) => {
                let _ = write_reply(&stream, &reply, false, Instant::now() + limits.write);
                return linger_close(stream);
            }
        };
        if let Err(stop) = skip_body(&mut stream, &mut pending, &head, started + limits.head, limits) {
            if let Stop::Refuse(reply) = stop {
                let _ = write_reply(&stream, &reply, false, Instant::now() + limits.write);
            }
            return linger_close(stream);
        }
        let mut reply = compute(shared, head.request);
        if let Some(subscription) = reply.stream.take() {
            return write_stream(&stream, &reply, subscription);
        }
        if write_reply(&stream, &reply, head.keep_alive, Instant::now() + limits.write).is_err() {
            return; // the client does not read: drop it
        }
        if !head.keep_alive {
            return linger_close(stream);
        }
    }
}

/// Read until `pending` holds a whole request head; returns its length (through the blank
/// line) and when its first byte was there. Refuses a line or head past the limits as
/// soon as the bytes that break them arrived.
fn read_head(stream: &mut TcpStream, pending: &mut Vec<u8>, limits: &Limits) -> Result<(usize, Instant), Stop> {
    let mut started = (!pending.is_empty()).then(Instant::now);
    let idle_until = Instant::now() + limits.idle;
    let mut scanned = 0;
    loop {
        if let Some(end) = head_end(pending, scanned) {
            return Ok((end, started.unwrap_or_else(Instant::now)));
        }
        scanned = pending.len().saturating_sub(3);
        let line_len = pending.iter().position(|&b| b == b'\n').unwrap_or(pending.len());
        if line_len > limits.max_line {
            return Err(Stop::Refuse(error_reply(
                414,
                "uri_too_long",
                &format!("request line longer than {} bytes", limits.max_line),
            )));
        }
        if pending.len() > limits.max_head {
            return Err(Stop::Refuse(error_reply(
                431,
                "header_too_large",
                &format!("request head longer than {} bytes", limits.max_head),
            )));
        }
        let deadline = started.map_or(idle_until, |t| t + limits.head);
        // Never read past the limits (plus one byte, to see them broken).
        let room = (limits.max_head + 1 - pending.len()).min(READ_CHUNK);
        match read_some(stream, pending, room, deadline) {
            Ok(0) if pending.is_empty() => return Err(Stop::Quiet),
            Ok(0) => {
                return Err(Stop::Refuse(error_reply(
                    400,
                    "bad_request",
                    "the request ended inside its head",
                )))
            }
            Ok(_) => {
                started.get_or_insert_with(Instant::now);
            }
            Err(e) if is_timeout(&e) && started.is_some() => {
                return Err(Stop::Refuse(error_reply(
                    408,
                    "request_timeout",
                    &format!("the request head did not arrive within {} s", limits.head.as_secs_f64()),
                )))
            }
            Err(_) => return Err(Stop::Quiet),
        }
    }
}

/// Where the head ends in `buf` (after its blank line: CRLF CRLF, or bare LFs), looking
/// from `from`.
fn head_end(buf: &[u8], from: usize) -> Option<usize> {
    let mut i = from;
    while i < buf.len() {
        if buf[i] == b'\n' {
            if buf.get(i + 1) == Some(&b'\n') {
                return Some(i + 2);
            }
            if buf.get(i + 1) == Some(&b'\r') && buf.get(i + 2) == Some(&b'\n') {
                return Some(i + 3);
            }
        }
        i += 1;
    }
    None
}

/// Read up to `room` bytes onto `buf` by `deadline`; the count (0: the peer closed).
fn read_some(stream: &mut TcpStream, buf: &mut Vec<u8>, room: usize, deadline: Instant) -> io::Result<usize> {
    let left = deadline.saturating_duration_since(Instant::now());
    if left.is_zero() {
        return Err(io::ErrorKind::TimedOut.into());
    }
    stream.set_read_timeout(Some(left))?;
    let mut chunk = [0u8; READ_CHUNK];
    let n = stream.read(&mut chunk[..room.min(READ_CHUNK)])?;
    buf.extend_from_slice(&chunk[..n]);
    Ok(n)
}

fn is_timeout(e: &io::Error) -> bool {
    matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut)
}

/// A parsed head.
struct Head {
    request: Request,
    keep_alive: bool,
    content_length: usize,
}

/// Parse a request head (request line, then `Name: value` lines); 400 or 505 for what is
/// not an HTTP/1.x request, 501 for a chunked body.
fn parse_head(bytes: &[u8]) -> Result<Head, Reply> {
    let text = std::str::from_utf8(bytes).map_err(|_| error_reply(400, "bad_request", "request head is not UTF-8"))?;
    let mut lines = text.split('\n').map(|l| l.strip_suffix('\r').unwrap_or(l));
    let line = lines.next().unwrap_or("");
    let mut parts = line.split(' ');
    let (Some(method), Some(target), Some(version), None) = (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return Err(error_reply(400, "bad_request", "malformed request line"));
    };
    if method.is_empty() || !method.bytes().all(|b| b.is_ascii_uppercase()) || !target.starts_with('/') {
        return Err(error_reply(400, "bad_request", "malformed request line"));
    }
    let mut keep_alive = match version {
        "HTTP/1.1" => true,
        "HTTP/1.0" => false,
        _ => {
            return Err(error_reply(
                505,
                "http_version",
                &format!("{version}: only HTTP/1.0 and 1.1 are served"),
            ))
        }
    };
    let mut host = None;
    let mut x_hexabot = None;
    let mut content_length = 0;
    for line in lines.filter(|l| !l.is_empty()) {
        let Some((name, value)) = line.split_once(':') else {
            return Err(error_reply(400, "bad_request", "malformed header line"));
        };
        let value = value.trim();
        if name.eq_ignore_ascii_case("host") {
            if host.is_some() {
                return Err(error_reply(400, "bad_request", "Host given twice"));
            }
            host = Some(value.to_string());
        } else if name.eq_ignore_ascii_case("x-hexabot") {
            x_hexabot = Some(value.to_string());
        } else if name.eq_ignore_ascii_case("connection") {
            for token in value.split(',').map(str::trim) {
                if token.eq_ignore_ascii_case("close") {
                    keep_alive = false;
                } else if token.eq_ignore_ascii_case("keep-alive") {
                    keep_alive = true;
                }
            }
        } else if name.eq_ignore_ascii_case("content-length") {
            content_length = value
                .parse()
                .map_err(|_| error_reply(400, "bad_request", "malformed Content-Length"))?;
        } else if name.eq_ignore_ascii_case("transfer-encoding") {
            return Err(error_reply(
                501,
                "not_implemented",
                "request bodies are not served (GET only)",
            ));
        }
    }
    Ok(Head {
        request: Request {
            method: method.to_string(),
            target: target.to_string(),
            host,
            x_hexabot,
        },
        keep_alive,
        content_length,
    })
}

/// Read and drop the request's body (this server has no use for one); 413 past the cap.
fn skip_body(
    stream: &mut TcpStream,
    pending: &mut Vec<u8>,
    head: &Head,
    deadline: Instant,
    limits: &Limits,
) -> Result<(), Stop> {
    if head.content_length > limits.max_body {
        return Err(Stop::Refuse(error_reply(
            413,
            "payload_too_large",
            &format!(
                "a body of {} bytes; at most {} (only GET is served)",
                head.content_length, limits.max_body
            ),
        )));
    }
    while pending.len() < head.content_length {
        let room = head.content_length - pending.len();
        match read_some(stream, pending, room, deadline) {
            Ok(0) | Err(_) => return Err(Stop::Quiet),
            Ok(_) => {}
        }
    }
    pending.drain(..head.content_length);
    Ok(())
}

/// Run the handler on its own thread within the budget: a panic is a 500, an overrun a
/// 503 (also when no place among the running handlers frees up within the budget).
fn compute(shared: &Shared, request: Request) -> Reply {
    let limits = &shared.limits;
    let Some(slot) = shared.computations.acquire(limits.budget) else {
        return error_reply(
            503,
            "busy",
            &format!(
                "{} requests are being computed and none ended within {} s; retry shortly",
                limits.max_computations,
                limits.budget.as_secs_f64()
            ),
        );
    };
    let handler = shared.handler.clone();
    let (tx, rx) = mpsc::sync_channel(1);
    let spawned = std::thread::Builder::new()
        .name("hexabot-view-work".into())
        .spawn(move || {
            let _slot = slot;
            let reply = catch_unwind(AssertUnwindSafe(|| handler(&request)));
            let _ = tx.send(reply);
        });
    if spawned.is_err() {
        return error_reply(503, "busy", "cannot start a worker; retry shortly");
    }
    match rx.recv_timeout(limits.budget) {
        Ok(Ok(reply)) => reply,
        Ok(Err(_)) | Err(mpsc::RecvTimeoutError::Disconnected) => error_reply(
            500,
            "internal",
            "the server failed on this request (a bug: please report it); it goes on serving",
        ),
        Err(mpsc::RecvTimeoutError::Timeout) => error_reply(
            503,
            "timed_out",
            &format!("the answer took longer than {} s", limits.budget.as_secs_f64()),
        ),
    }
}

/// A count of places (the handlers running), waited for with a deadline.
struct Places {
    free: Mutex<usize>,
    freed: Condvar,
}

impl Places {
    fn new(n: usize) -> Arc<Self> {
        Arc::new(Places {
            free: Mutex::new(n),
            freed: Condvar::new(),
        })
    }

    /// Take a place, waiting at most `wait`; `None` when none freed up.
    fn acquire(self: &Arc<Self>, wait: Duration) -> Option<Place> {
        let guard = self.free.lock().unwrap_or_else(|e| e.into_inner());
        let (mut free, _) = self
            .freed
            .wait_timeout_while(guard, wait, |free| *free == 0)
            .unwrap_or_else(|e| e.into_inner());
        if *free == 0 {
            return None;
        }
        *free -= 1;
        Some(Place(self.clone()))
    }
}

/// A place among the running handlers, given back when dropped.
struct Place(Arc<Places>);

impl Drop for Place {
    fn drop(&mut self) {
        *self.0.free.lock().unwrap_or_else(|e| e.into_inner()) += 1;
        self.0.freed.notify_one();
    }
}

/// A JSON error answer `{"error": {"kind", "message"}}`.
pub fn error_reply(status: u16, kind: &'static str, message: &str) -> Reply {
    Reply {
        status,
        content_type: JSON,
        body: crate::failure::Failure::new(kind, message)
            .to_json()
            .to_string()
            .into_bytes()
            .into(),
        stream: None,
        allow: None,
    }
}

/// `Content-Type` of JSON answers.
pub const JSON: &str = "application/json; charset=utf-8";

/// Write `reply` (status line, headers, body) by `deadline`.
fn write_reply(stream: &TcpStream, reply: &Reply, keep_alive: bool, deadline: Instant) -> io::Result<()> {
    let mut head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\n\
         X-Content-Type-Options: nosniff\r\nContent-Security-Policy: {CONTENT_SECURITY_POLICY}\r\n",
        reply.status,
        reason(reply.status),
        reply.content_type,
        reply.body.len()
    );
    if let Some(allow) = reply.allow {
        head.push_str(&format!("Allow: {allow}\r\n"));
    }
    head.push_str(if keep_alive {
        "Connection: keep-alive\r\n\r\n"
    } else {
        "Connection: close\r\n\r\n"
    });
    write_by(stream, head.as_bytes(), deadline)?;
    write_by(stream, &reply.body, deadline)
}

/// Write the head of an event stream, then every frame of `subscription` as one event
/// (`data: FRAME`, a blank line), each within [`STREAM_WRITE`], until a write fails; then
/// close. The frame is one line of JSON.
fn write_stream(stream: &TcpStream, reply: &Reply, mut subscription: super::feed::Subscription) {
    let head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nCache-Control: no-store\r\n\
         X-Content-Type-Options: nosniff\r\nContent-Security-Policy: {CONTENT_SECURITY_POLICY}\r\n\
         Connection: close\r\n\r\n",
        reply.status,
        reason(reply.status),
        reply.content_type,
    );
    if write_by(stream, head.as_bytes(), Instant::now() + STREAM_WRITE).is_err() {
        return;
    }
    let mut event = Vec::with_capacity(16 * 1024);
    loop {
        event.clear();
        match subscription.next(STREAM_HEARTBEAT) {
            Some(frame) => {
                event.extend_from_slice(b"data: ");
                event.extend_from_slice(frame.as_bytes());
                event.extend_from_slice(b"\n\n");
            }
            None => event.extend_from_slice(b": waiting for the engine\n\n"),
        }
        if write_by(stream, &event, Instant::now() + STREAM_WRITE).is_err() {
            let _ = stream.shutdown(Shutdown::Both);
            return;
        }
    }
}

/// Write all of `bytes` by `deadline` (a client reading slowly cannot stretch it).
fn write_by(mut stream: &TcpStream, mut bytes: &[u8], deadline: Instant) -> io::Result<()> {
    while !bytes.is_empty() {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(io::ErrorKind::TimedOut.into());
        }
        stream.set_write_timeout(Some(left))?;
        match stream.write(bytes) {
            Ok(0) => return Err(io::ErrorKind::WriteZero.into()),
            Ok(n) => bytes = &bytes[n..],
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// Close after an answer without losing it: stop sending, then read and drop what the
/// client still sends for a moment (closing with unread input would reset the connection
/// and could discard the answer before the client read it).
fn linger_close(mut stream: TcpStream) {
    let _ = stream.shutdown(Shutdown::Write);
    let until = Instant::now() + LINGER;
    let mut drained = 0;
    let mut sink = [0u8; READ_CHUNK];
    while drained < LINGER_BYTES {
        let left = until.saturating_duration_since(Instant::now());
        if left.is_zero() || stream.set_read_timeout(Some(left)).is_err() {
            break;
        }
        match stream.read(&mut sink) {
            Ok(0) | Err(_) => break,
            Ok(n) => drained += n,
        }
    }
}

/// The reason phrase of the statuses this server sends.
fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        204 => "No Content",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        413 => "Payload Too Large",
        414 => "URI Too Long",
        422 => "Unprocessable Content",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        501 => "Not Implemented",
        503 => "Service Unavailable",
        505 => "HTTP Version Not Supported",
        _ => "",
    }
}

#[cfg(test)]
mod tests {
    use super::{head_end, parse_head, serve, Limits, Reply, Request, LIMITS};
    use std::io::{Read, Write};
    use std::sync::Arc;
    use std::time::{Duration, Instant};

    /// The budget of the test server's handlers: short, so the test is quick, and longer
    /// than printing a panic's backtrace (RUST_BACKTRACE, a debug build).
    const BUDGET: Duration = Duration::from_secs(2);

    /// GET `target` over HTTP/1.0 from `addr`: the status.
    fn status_of(addr: std::net::SocketAddr, target: &str) -> u16 {
        let mut s = std::net::TcpStream::connect(addr).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
        s.write_all(format!("GET {target} HTTP/1.0\r\n\r\n").as_bytes())
            .unwrap();
        let mut answer = String::new();
        s.read_to_string(&mut answer).unwrap();
        answer.split(' ').nth(1).unwrap().parse().unwrap()
    }

    #[test]
    fn a_handler_that_panics_or_overruns_its_budget_is_answered_and_the_server_goes_on() {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap();
        let handler = |r: &Request| {
            match r.target.as_str() {
                "/panic" => panic!("a handler's bug"),
                "/endless" => std::thread::sleep(Duration::from_secs(3600)),
                _ => {}
            }
            Reply {
                status: 200,
                content_type: "text/plain",
                body: b"ok"[..].into(),
                stream: None,
                allow: None,
            }
        };
        let limits = Limits {
            budget: BUDGET,
            max_computations: 2,
            ..LIMITS
        };
        std::thread::spawn(move || serve(listener, Arc::new(handler), limits));
        assert_eq!(status_of(addr, "/panic"), 500);
        let t = Instant::now();
        assert_eq!(status_of(addr, "/endless"), 503);
        assert!(t.elapsed() < 3 * BUDGET, "{:?}", t.elapsed());
        assert_eq!(status_of(addr, "/"), 200, "one place of two is still free");
        // Both places taken by endless handlers: the next request waits one budget, then 503.
        assert_eq!(status_of(addr, "/endless"), 503);
        assert_eq!(status_of(addr, "/"), 503);
    }

    #[test]
    fn a_head_ends_at_its_blank_line_with_or_without_carriage_returns() {
        assert_eq!(head_end(b"GET / HTTP/1.1\r\nHost: a\r\n\r\nGET", 0), Some(27));
        assert_eq!(head_end(b"GET / HTTP/1.1\nHost: a\n\n", 0), Some(24));
        assert_eq!(head_end(b"GET / HTTP/1.1\r\nHost: a\r\n", 0), None);
    }

    #[test]
    fn heads_are_parsed_and_malformed_ones_refused() {
        let h = parse_head(b"GET /api/fk?q=1 HTTP/1.1\r\nHost: x:1\r\nConnection: close\r\n\r\n")
            .ok()
            .unwrap();
        assert_eq!(h.request.target, "/api/fk?q=1");
        assert_eq!(h.request.host.as_deref(), Some("x:1"));
        assert!(!h.keep_alive);
        assert!(parse_head(b"GET / HTTP/1.0\r\n\r\n")
            .ok()
            .is_some_and(|h| !h.keep_alive));
        for bad in [
            &b"GET /\r\n\r\n"[..],
            b"GET  / HTTP/1.1\r\n\r\n",
            b"GET / HTTP/2\r\n\r\n",
            b"GET / HTTP/1.1\r\nno colon\r\n\r\n",
            b"GET / HTTP/1.1\r\nContent-Length: -1\r\n\r\n",
            b"POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n",
        ] {
            assert!(parse_head(bad).is_err(), "{}", String::from_utf8_lossy(bad));
        }
    }
}
