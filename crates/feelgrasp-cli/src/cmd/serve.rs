//! `feelgrasp serve`: a long-running service speaking JSON lines, on
//! standard input and output or, with `--listen`, over TCP (docs/service.md).
//!
//! - [`protocol`]: requests and answers, errors naming the field;
//! - [`lines`]: reading lines with a maximum length;
//! - [`service`]: the workers and the timer of requests with a time limit;
//! - [`session`]: a client's reading, running and writing;
//! - [`tcp`]: the listener, clients in parallel, the clean stop;
//! - [`cache`]: hands, meshes and analyses loaded once, by name;
//! - [`ops`] and [`feel_update`]: what each request does, through the
//!   command line's own code paths.

mod cache;
mod feel_update;
mod lines;
mod ops;
mod protocol;
mod service;
mod session;
mod tcp;

use clap::Args;

use crate::exit::bad_input;
use service::{Service, Settings};
use session::run_session;

/// Arguments of `feelgrasp serve`.
#[derive(Args)]
pub struct ServeArgs {
    /// Serve TCP clients on PORT (of 127.0.0.1) or HOST:PORT instead of
    /// standard input and output; port 0 picks a free one. The address is
    /// printed first, as {"listening": "HOST:PORT"}.
    #[arg(long, value_name = "[HOST:]PORT")]
    pub listen: Option<String>,
    /// Worker threads that run the requests with a time limit (the others
    /// run on their client's own thread) [default: the number of cores].
    #[arg(long)]
    pub workers: Option<usize>,
    /// Longest request line in bytes; a longer one is skipped with an error answer.
    #[arg(long, default_value_t = 1 << 20)]
    pub max_line: usize,
    /// Most TCP clients served at once; one more gets a `busy` answer.
    #[arg(long, default_value_t = 64)]
    pub max_clients: usize,
    /// A client whose answers not yet written reach this many is not read
    /// until they are written.
    #[arg(long, default_value_t = 256)]
    pub max_pending: usize,
    /// Time limit (seconds) of requests that set no `time_limit` [default: none].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub time_limit: Option<String>,
    /// Entries kept in each cache (hands, meshes, analyses).
    #[arg(long, default_value_t = 32)]
    pub cache: usize,
}

/// Runs `feelgrasp serve`: until standard input ends or a `shutdown`
/// request, or with `--listen` until a `shutdown` request.
pub fn run(args: ServeArgs) -> anyhow::Result<()> {
    let positive = |value: usize, flag: &str| {
        if value == 0 {
            Err(bad_input(format!("{flag}: must be at least 1")))
        } else {
            Ok(value)
        }
    };
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let time_limit = match &args.time_limit {
        None => None,
        Some(text) => Some(
            protocol::seconds(
                &text
                    .trim()
                    .parse::<f64>()
                    .map_or(serde_json::Value::Null, Into::into),
            )
            .map_err(|m| bad_input(format!("--time-limit {text}: {m}")))?,
        ),
    };
    let settings = Settings {
        workers: positive(args.workers.unwrap_or(cores), "--workers")?,
        max_line: positive(args.max_line, "--max-line")?,
        max_pending: positive(args.max_pending, "--max-pending")?,
        time_limit,
        cache_entries: positive(args.cache, "--cache")?,
    };
    let max_clients = positive(args.max_clients, "--max-clients")?;
    let service = Service::start(settings)
        .map_err(|e| anyhow::anyhow!("cannot start the service's threads: {e}"))?;
    match &args.listen {
        Some(listen) => tcp::serve(&service, listen, max_clients),
        None => {
            run_session(&service, std::io::stdin(), std::io::stdout(), || {});
            Ok(())
        }
    }
}
