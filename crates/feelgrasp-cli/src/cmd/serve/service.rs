//! The service's machinery: a bounded pool of workers that run requests,
//! a timer that answers `timeout` when a request's limit passes first, and
//! sessions — one per client (a TCP connection, or standard input and
//! output) — that read request lines and write answer lines.
//!
//! Every request read gets exactly one answer: a [`Ticket`] is answered
//! once, by whichever comes first of its worker and its deadline. A
//! session's answers are written by a thread of its own, so a worker never
//! waits on a slow client; a session stops reading while it has
//! `max_pending` answers not yet written, which bounds its memory.

use std::collections::BinaryHeap;
use std::io::{Read, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Condvar, Mutex, OnceLock, Weak};
use std::time::{Duration, Instant};

use serde_json::{Map, Value};

use super::cache::Caches;
use super::lines::{Line, LineReader};
use super::protocol::{answer, parse_request, Failure, Kind, Op, Request};

/// How the service runs.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Worker threads running requests.
    pub workers: usize,
    /// Longest request line (bytes, newline excluded).
    pub max_line: usize,
    /// Answers not yet written after which a session stops reading.
    pub max_pending: usize,
    /// Time limit of requests that set none.
    pub time_limit: Option<Duration>,
    /// Entries kept per cache (hands, meshes, analyses).
    pub cache_entries: usize,
}

/// The shared state: settings, caches, the workers' queue and the timer.
pub struct Service {
    /// How it runs.
    pub settings: Settings,
    /// Hands, meshes and analyses loaded once, by name.
    pub caches: Caches,
    jobs: Mutex<mpsc::Sender<Job>>,
    timer: Arc<Timer>,
    shutting_down: AtomicBool,
    on_shutdown: OnceLock<Box<dyn Fn() + Send + Sync>>,
}

/// A request waiting for a worker.
struct Job {
    ticket: Arc<Ticket>,
    op: Op,
    body: Map<String, Value>,
}

impl Service {
    /// Starts the workers and the timer.
    pub fn start(settings: Settings) -> Arc<Service> {
        let (tx, rx) = mpsc::channel::<Job>();
        let service = Arc::new(Service {
            caches: Caches::new(settings.cache_entries),
            settings,
            jobs: Mutex::new(tx),
            timer: Timer::start(),
            shutting_down: AtomicBool::new(false),
            on_shutdown: OnceLock::new(),
        });
        let rx = Arc::new(Mutex::new(rx));
        for k in 0..service.settings.workers.max(1) {
            let (service, rx) = (Arc::clone(&service), Arc::clone(&rx));
            std::thread::Builder::new()
                .name(format!("serve-worker-{k}"))
                .spawn(move || work(&service, &rx))
                .expect("cannot start a worker thread");
        }
        service
    }

    /// Sets what [`Service::shut_down`] does besides raising the flag
    /// (the TCP listener stops accepting and stops its connections' reading).
    pub fn set_shutdown_hook(&self, hook: impl Fn() + Send + Sync + 'static) {
        let _ = self.on_shutdown.set(Box::new(hook));
    }

    /// Whether a `shutdown` request came.
    pub fn is_shutting_down(&self) -> bool {
        self.shutting_down.load(Ordering::SeqCst)
    }

    /// Stops the service reading requests (once).
    pub fn shut_down(&self) {
        if !self.shutting_down.swap(true, Ordering::SeqCst) {
            if let Some(hook) = self.on_shutdown.get() {
                hook();
            }
        }
    }

    fn submit(&self, session: &Arc<Session>, line: usize, request: Request) {
        let ticket = Arc::new(Ticket {
            id: request.id,
            line,
            session: Arc::clone(session),
            answered: AtomicBool::new(false),
        });
        session.add_pending();
        if let Some(limit) = request.time_limit.or(self.settings.time_limit) {
            self.timer.add(limit, &ticket);
        }
        let job = Job {
            ticket,
            op: request.op,
            body: request.body,
        };
        let sent = self.jobs.lock().map(|tx| tx.send(job));
        if let Ok(Err(mpsc::SendError(job))) = sent {
            job.ticket
                .answer(Err(Failure::of(Kind::Failed, "the workers have stopped")));
        }
    }
}

/// A worker: runs jobs until the queue closes. A job whose answer was
/// already given (its time limit passed while it waited) or whose client
/// is gone is dropped unrun; a panic becomes a `failed` answer.
fn work(service: &Service, jobs: &Mutex<mpsc::Receiver<Job>>) {
    loop {
        let job = match jobs.lock() {
            Ok(rx) => rx.recv(),
            Err(_) => return,
        };
        let Ok(job) = job else { return };
        if job.ticket.is_answered() || job.ticket.session.is_dead() {
            continue;
        }
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            super::ops::handle(service, job.op, job.body)
        }))
        .unwrap_or_else(|panic| {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(Failure::of(
                Kind::Failed,
                format!("internal error while answering: {what}"),
            ))
        });
        job.ticket.answer(outcome);
    }
}

/// One request's answer, given at most once.
pub struct Ticket {
    id: Value,
    line: usize,
    session: Arc<Session>,
    answered: AtomicBool,
}

impl Ticket {
    /// Answers the request, unless it was answered already.
    fn answer(&self, outcome: Result<String, Failure>) {
        if !self.answered.swap(true, Ordering::SeqCst) {
            self.session.send(answer(&self.id, self.line, &outcome));
        }
    }

    fn is_answered(&self) -> bool {
        self.answered.load(Ordering::SeqCst)
    }
}

/// Deadlines of the requests with a time limit.
struct Timer {
    queue: Mutex<Deadlines>,
    wake: Condvar,
}

#[derive(Default)]
struct Deadlines {
    heap: BinaryHeap<Deadline>,
    /// The heap's length after the last sweep of answered tickets.
    swept: usize,
}

/// A ticket's deadline; the heap's top is the earliest.
struct Deadline {
    at: Instant,
    limit: Duration,
    ticket: Weak<Ticket>,
}

impl PartialEq for Deadline {
    fn eq(&self, other: &Self) -> bool {
        self.at == other.at
    }
}
impl Eq for Deadline {}
impl PartialOrd for Deadline {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Deadline {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.at.cmp(&self.at)
    }
}

impl Timer {
    fn start() -> Arc<Timer> {
        let timer = Arc::new(Timer {
            queue: Mutex::new(Deadlines::default()),
            wake: Condvar::new(),
        });
        let t = Arc::clone(&timer);
        std::thread::Builder::new()
            .name("serve-timer".into())
            .spawn(move || t.run())
            .expect("cannot start the timer thread");
        timer
    }

    fn add(&self, limit: Duration, ticket: &Arc<Ticket>) {
        let Ok(mut q) = self.queue.lock() else { return };
        // Far deadlines are kept as a day: the answer comes long before.
        let at = Instant::now() + limit.min(Duration::from_secs(86_400));
        q.heap.push(Deadline {
            at,
            limit,
            ticket: Arc::downgrade(ticket),
        });
        // Answered tickets wait in the heap for their deadline; when it has
        // doubled since the last sweep, they are swept out.
        if q.heap.len() > 1024 + 2 * q.swept {
            q.heap
                .retain(|d| d.ticket.upgrade().is_some_and(|t| !t.is_answered()));
            q.swept = q.heap.len();
        }
        self.wake.notify_one();
    }

    fn run(&self) {
        let Ok(mut q) = self.queue.lock() else { return };
        loop {
            let now = Instant::now();
            while q.heap.peek().is_some_and(|d| d.at <= now) {
                let due = q.heap.pop().expect("peeked");
                if let Some(ticket) = due.ticket.upgrade() {
                    ticket.answer(Err(Failure {
                        kind: Kind::Timeout,
                        field: Some("time_limit".into()),
                        message: format!(
                            "no answer within the time limit of {} s; the work itself finishes in the background and its result is dropped",
                            due.limit.as_secs_f64()
                        ),
                    }));
                }
            }
            let wait = q.heap.peek().map(|d| d.at.saturating_duration_since(now));
            q = match wait {
                Some(w) => match self.wake.wait_timeout(q, w) {
                    Ok((q, _)) => q,
                    Err(_) => return,
                },
                None => match self.wake.wait(q) {
                    Ok(q) => q,
                    Err(_) => return,
                },
            };
        }
    }
}

/// What a session's writer thread is handed.
enum Out {
    Line(String),
    Close,
}

/// One client: its answer queue and how many of its answers are not yet
/// written.
struct Session {
    out: Mutex<mpsc::Sender<Out>>,
    pending: Mutex<usize>,
    changed: Condvar,
    dead: AtomicBool,
}

impl Session {
    fn send(&self, line: String) {
        if let Ok(tx) = self.out.lock() {
            let _ = tx.send(Out::Line(line));
        }
    }

    fn add_pending(&self) {
        if let Ok(mut p) = self.pending.lock() {
            *p += 1;
        }
    }

    fn written(&self, n: usize) {
        if let Ok(mut p) = self.pending.lock() {
            *p = p.saturating_sub(n);
            self.changed.notify_all();
        }
    }

    fn is_dead(&self) -> bool {
        self.dead.load(Ordering::SeqCst)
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

    /// Answers at once, on the reading thread (a line that is no request).
    fn reply(&self, id: &Value, line: usize, outcome: Result<String, Failure>) {
        self.add_pending();
        self.send(answer(id, line, &outcome));
    }
}

/// Serves one client: reads request lines from `input` until it ends (or a
/// `shutdown`), hands them to the workers, and returns once every answer is
/// written to `output` (or `output` failed; then `on_write_failure` runs
/// once, e.g. to close the connection so that the reading stops too).
pub fn run_session<R, W, F>(service: &Arc<Service>, input: R, output: W, on_write_failure: F)
where
    R: Read,
    W: Write + Send + 'static,
    F: FnOnce() + Send + 'static,
{
    let (tx, rx) = mpsc::channel::<Out>();
    let session = Arc::new(Session {
        out: Mutex::new(tx),
        pending: Mutex::new(0),
        changed: Condvar::new(),
        dead: AtomicBool::new(false),
    });
    let writer = {
        let session = Arc::clone(&session);
        std::thread::Builder::new()
            .name("serve-writer".into())
            .spawn(move || write_answers(&rx, output, &session, on_write_failure))
    };
    let Ok(writer) = writer else {
        eprintln!("feelgrasp serve: cannot start a writer thread; client dropped");
        return;
    };
    let max = service.settings.max_pending.max(1);
    let mut lines = LineReader::new(input, service.settings.max_line);
    let mut number = 0usize;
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
                session.reply(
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
            Err((id, failure)) => session.reply(&id, number, Err(failure)),
            Ok(request) if request.op == Op::Shutdown => {
                let ack = serde_json::json!({"shutdown": true}).to_string();
                session.reply(&request.id, number, Ok(ack));
                service.shut_down();
                break;
            }
            Ok(request) => service.submit(&session, number, request),
        }
    }
    session.wait_while(|p| p > 0);
    if let Ok(tx) = session.out.lock() {
        let _ = tx.send(Out::Close);
    }
    let _ = writer.join();
}

/// The writer thread: writes answer lines, flushing when none is waiting.
fn write_answers<W: Write, F: FnOnce()>(
    rx: &mpsc::Receiver<Out>,
    output: W,
    session: &Session,
    on_failure: F,
) {
    let mut out = std::io::BufWriter::with_capacity(64 * 1024, output);
    let mut on_failure = Some(on_failure);
    let mut closing = false;
    while !closing {
        let Ok(Out::Line(first)) = rx.recv() else {
            break;
        };
        let mut written = 0usize;
        let mut line = Some(first);
        while let Some(text) = line.take() {
            if !session.is_dead() {
                let ok = out
                    .write_all(text.as_bytes())
                    .and_then(|_| out.write_all(b"\n"));
                if ok.is_err() {
                    session.dead.store(true, Ordering::SeqCst);
                }
            }
            written += 1;
            match rx.try_recv() {
                Ok(Out::Line(t)) => line = Some(t),
                Ok(Out::Close) => closing = true,
                Err(_) => {}
            }
        }
        if !session.is_dead() && out.flush().is_err() {
            session.dead.store(true, Ordering::SeqCst);
        }
        if session.is_dead() {
            if let Some(f) = on_failure.take() {
                f();
            }
        }
        session.written(written);
    }
    let _ = out.flush();
}
