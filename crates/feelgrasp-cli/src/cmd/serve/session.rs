//! A session: one client (a TCP connection, or standard input and output).
//! Its thread reads request lines and runs each request without a time
//! limit itself, in order, writing the answer before it reads the next
//! line; a request with a time limit goes to the service's workers, and
//! its answer, whenever it comes (from the worker or the timer), is
//! written by the session's writer thread, so that a worker never waits on
//! a slow client. The session stops reading while `max_pending` of those
//! answers are not yet written, which bounds what a client that does not
//! read can make the service hold.

use std::io::{BufWriter, Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Condvar, Mutex};
use std::time::Duration;

use serde_json::Value;

use super::lines::{Line, LineReader};
use super::protocol::{answer, parse_request, Failure, Kind, Op};
use super::service::Service;

/// What the writer thread is handed.
enum Out {
    Line(String),
    Close,
}

/// Where one client's answers go.
pub struct Session {
    output: Mutex<BufWriter<Box<dyn Write + Send>>>,
    queue: Mutex<mpsc::Sender<Out>>,
    /// Answers queued for the writer thread and not yet written.
    pending: Mutex<usize>,
    changed: Condvar,
    dead: AtomicBool,
    on_failure: Mutex<Option<Box<dyn FnOnce() + Send>>>,
}

impl Session {
    /// Queues an answer for the writer thread (workers and the timer).
    pub fn send(&self, line: String) {
        if let Ok(tx) = self.queue.lock() {
            let _ = tx.send(Out::Line(line));
        }
    }

    /// Counts an answer that will come through [`Session::send`].
    pub fn add_pending(&self) {
        if let Ok(mut p) = self.pending.lock() {
            *p += 1;
        }
    }

    /// Whether the client can no longer be written to.
    pub fn is_dead(&self) -> bool {
        self.dead.load(Ordering::SeqCst)
    }

    /// Writes answer lines and flushes; a failure marks the client gone.
    fn write(&self, lines: &[String]) {
        if self.is_dead() {
            return;
        }
        let ok = self.output.lock().is_ok_and(|mut out| {
            lines.iter().all(|l| {
                out.write_all(l.as_bytes())
                    .and_then(|_| out.write_all(b"\n"))
                    .is_ok()
            }) && out.flush().is_ok()
        });
        if !ok {
            self.dead.store(true, Ordering::SeqCst);
            if let Some(f) = self.on_failure.lock().ok().and_then(|mut f| f.take()) {
                f();
            }
        }
    }

    fn written(&self, n: usize) {
        if let Ok(mut p) = self.pending.lock() {
            *p = p.saturating_sub(n);
            self.changed.notify_all();
        }
    }

    /// Waits while `busy(pending)` holds and the client can still be written to.
    fn wait_while(&self, busy: impl Fn(usize) -> bool) {
        let Ok(mut p) = self.pending.lock() else {
            return;
        };
        while busy(*p) && !self.is_dead() {
            p = match self.changed.wait_timeout(p, Duration::from_millis(200)) {
                Ok((p, _)) => p,
                Err(_) => return,
            };
        }
    }
}

/// Serves one client: reads request lines from `input` until it ends (or a
/// `shutdown`), and returns once every answer is written to `output` (or
/// `output` failed; then `on_write_failure` runs once, e.g. to close the
/// connection so that the reading stops too).
pub fn run_session<R, W, F>(service: &Arc<Service>, input: R, output: W, on_write_failure: F)
where
    R: Read,
    W: Write + Send + 'static,
    F: FnOnce() + Send + 'static,
{
    let (tx, rx) = mpsc::channel::<Out>();
    let session = Arc::new(Session {
        output: Mutex::new(BufWriter::with_capacity(64 * 1024, Box::new(output))),
        queue: Mutex::new(tx),
        pending: Mutex::new(0),
        changed: Condvar::new(),
        dead: AtomicBool::new(false),
        on_failure: Mutex::new(Some(Box::new(on_write_failure))),
    });
    let writer = {
        let session = Arc::clone(&session);
        std::thread::Builder::new()
            .name("serve-writer".into())
            .spawn(move || write_queued(&rx, &session))
    };
    let Ok(writer) = writer else {
        eprintln!("feelgrasp serve: cannot start a writer thread; client dropped");
        return;
    };
    read_requests(service, &session, input);
    session.wait_while(|p| p > 0);
    if let Ok(tx) = session.queue.lock() {
        let _ = tx.send(Out::Close);
    }
    let _ = writer.join();
}

/// The session's reading loop.
fn read_requests<R: Read>(service: &Arc<Service>, session: &Arc<Session>, input: R) {
    let max = service.settings.max_pending.max(1);
    let mut lines = LineReader::new(input, service.settings.max_line);
    let mut number = 0usize;
    let reply = |id: &Value, line: usize, outcome: Result<String, Failure>| {
        session.write(&[answer(id, line, &outcome)])
    };
    while !session.is_dead() {
        session.wait_while(|p| p >= max);
        // A read error (a connection reset) ends the client like its end.
        let Ok(Some(line)) = lines.next_line() else {
            break;
        };
        number += 1;
        let bytes = match line {
            Line::TooLong(n) => {
                let message = format!(
                    "line {number} is {n} bytes, over the maximum of {} (--max-line); skipped",
                    service.settings.max_line
                );
                reply(
                    &Value::Null,
                    number,
                    Err(Failure::of(Kind::LineTooLong, message)),
                );
                continue;
            }
            Line::Text(bytes) => bytes,
        };
        if bytes.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        match parse_request(&bytes) {
            Err((id, failure)) => reply(&id, number, Err(failure)),
            Ok(request) if request.op == Op::Shutdown => {
                let ack = serde_json::json!({"shutdown": true}).to_string();
                reply(&request.id, number, Ok(ack));
                service.shut_down();
                break;
            }
            Ok(request) if service.time_limit(&request).is_some() => {
                service.submit(session, number, request)
            }
            Ok(request) => {
                let outcome = service.run(request.op, request.body);
                reply(&request.id, number, outcome);
            }
        }
    }
}

/// The writer thread: writes the answers of the workers and the timer as
/// they come, a batch at a time, until told to close.
fn write_queued(rx: &mpsc::Receiver<Out>, session: &Session) {
    let mut closing = false;
    while !closing {
        let Ok(Out::Line(first)) = rx.recv() else {
            break;
        };
        let mut batch = vec![first];
        loop {
            match rx.try_recv() {
                Ok(Out::Line(line)) => batch.push(line),
                Ok(Out::Close) => {
                    closing = true;
                    break;
                }
                Err(_) => break,
            }
        }
        session.write(&batch);
        session.written(batch.len());
    }
}
