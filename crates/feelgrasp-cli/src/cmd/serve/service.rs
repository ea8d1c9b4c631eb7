//! The service's machinery: a bounded pool of workers that run the
//! requests with a time limit, and a timer that answers `timeout` when a
//! request's limit passes before its worker is done. Requests without a
//! time limit are run by their session's own thread ([`super::session`]).
//!
//! Every request read gets exactly one answer: a [`Ticket`] is answered
//! once, by whichever comes first of its worker and its deadline.

use std::collections::BinaryHeap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Condvar, Mutex, OnceLock, Weak};
use std::time::{Duration, Instant};

use serde_json::{Map, Value};

use super::cache::Caches;
use super::protocol::{answer, Failure, Kind, Op, Request};
use super::session::Session;

/// How the service runs.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Worker threads running the requests with a time limit.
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
    pub fn start(settings: Settings) -> std::io::Result<Arc<Service>> {
        let (tx, rx) = mpsc::channel::<Job>();
        let service = Arc::new(Service {
            caches: Caches::new(settings.cache_entries),
            settings,
            jobs: Mutex::new(tx),
            timer: Timer::start()?,
            shutting_down: AtomicBool::new(false),
            on_shutdown: OnceLock::new(),
        });
        let rx = Arc::new(Mutex::new(rx));
        for k in 0..service.settings.workers.max(1) {
            let (service, rx) = (Arc::clone(&service), Arc::clone(&rx));
            std::thread::Builder::new()
                .name(format!("serve-worker-{k}"))
                .spawn(move || work(&service, &rx))?;
        }
        Ok(service)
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

    /// The time limit of `request`: its own, else the service's.
    pub fn time_limit(&self, request: &Request) -> Option<Duration> {
        request.time_limit.or(self.settings.time_limit)
    }

    /// Runs a request (not `shutdown`) on the calling thread; a panic
    /// becomes a `failed` answer.
    pub fn run(&self, op: Op, body: Map<String, Value>) -> Result<String, Failure> {
        catch_unwind(AssertUnwindSafe(|| super::ops::handle(self, op, body))).unwrap_or_else(
            |panic| {
                let what = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_default();
                Err(Failure::of(
                    Kind::Failed,
                    format!("internal error while answering: {what}"),
                ))
            },
        )
    }

    /// Hands a request with a time limit to the workers; its answer goes
    /// to `session`'s writer thread.
    pub fn submit(&self, session: &Arc<Session>, line: usize, request: Request) {
        let limit = self.time_limit(&request);
        let ticket = Arc::new(Ticket {
            id: request.id,
            line,
            session: Arc::clone(session),
            answered: AtomicBool::new(false),
        });
        session.add_pending();
        if let Some(limit) = limit {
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
/// is gone is dropped unrun.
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
        job.ticket.answer(service.run(job.op, job.body));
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
    fn start() -> std::io::Result<Arc<Timer>> {
        let timer = Arc::new(Timer {
            queue: Mutex::new(Deadlines::default()),
            wake: Condvar::new(),
        });
        let t = Arc::clone(&timer);
        std::thread::Builder::new()
            .name("serve-timer".into())
            .spawn(move || t.run())?;
        Ok(timer)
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
