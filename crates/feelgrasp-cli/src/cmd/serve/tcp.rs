//! The service on TCP: a listener, a session per connection (each on a
//! thread of its own, so clients are served in parallel), at most
//! `max_clients` at once, and a clean stop on `shutdown`: the listener
//! stops accepting, every connection stops being read, and once every
//! request read has its answer written the connections close.

use std::collections::HashMap;
use std::io::Write;
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

use serde_json::Value;

use super::protocol::{answer, Failure, Kind};
use super::service::Service;
use super::session::run_session;
use crate::exit::bad_input;

/// A client that takes none of its answers for this long is dropped (its
/// answers are discarded), so that it cannot hold the service at shutdown.
const WRITE_TIMEOUT: Duration = Duration::from_secs(60);

/// The connections being served, to stop their reading on shutdown.
#[derive(Default)]
struct Clients {
    open: Mutex<HashMap<u64, TcpStream>>,
    closed: Condvar,
}

/// `PORT` (on 127.0.0.1) or `HOST:PORT`.
fn address(text: &str) -> anyhow::Result<SocketAddr> {
    let with_host = match text.parse::<u16>() {
        Ok(port) => format!("127.0.0.1:{port}"),
        Err(_) => text.to_string(),
    };
    with_host
        .to_socket_addrs()
        .ok()
        .and_then(|mut a| a.next())
        .ok_or_else(|| bad_input(format!("--listen {text}: expected PORT or HOST:PORT")))
}

/// Where to connect to wake the listener: its own address, the loopback
/// one when it listens on every interface.
fn wake_address(local: SocketAddr) -> SocketAddr {
    let mut a = local;
    if a.ip().is_unspecified() {
        a.set_ip(match a {
            SocketAddr::V4(_) => std::net::Ipv4Addr::LOCALHOST.into(),
            SocketAddr::V6(_) => std::net::Ipv6Addr::LOCALHOST.into(),
        });
    }
    a
}

/// Serves TCP clients on `listen` until a `shutdown` request. The bound
/// address is printed first, as `{"listening": "127.0.0.1:PORT"}` on
/// standard output.
pub fn serve(service: &Arc<Service>, listen: &str, max_clients: usize) -> anyhow::Result<()> {
    let addr = address(listen)?;
    let listener = TcpListener::bind(addr)
        .map_err(|e| bad_input(format!("--listen {listen}: cannot listen on {addr}: {e}")))?;
    let local = listener.local_addr()?;
    {
        let mut out = std::io::stdout().lock();
        writeln!(
            out,
            "{}",
            serde_json::json!({"listening": local.to_string()})
        )?;
        out.flush()?;
    }
    eprintln!("feelgrasp serve: listening on {local}");
    let clients = Arc::new(Clients::default());
    {
        let clients = Arc::clone(&clients);
        service.set_shutdown_hook(move || {
            if let Ok(open) = clients.open.lock() {
                for stream in open.values() {
                    let _ = stream.shutdown(Shutdown::Read);
                }
            }
            // The listener waits in `accept`: a connection wakes it.
            let _ = TcpStream::connect_timeout(&wake_address(local), Duration::from_secs(1));
        });
    }
    let mut next_id = 0u64;
    for conn in listener.incoming() {
        if service.is_shutting_down() {
            break;
        }
        let stream = match conn {
            Ok(s) => s,
            Err(e) => {
                // Out of file descriptors, say: wait a little, go on.
                eprintln!("feelgrasp serve: cannot accept a connection: {e}");
                std::thread::sleep(Duration::from_millis(50));
                continue;
            }
        };
        next_id += 1;
        if let Err(e) = start_client(service, &clients, stream, next_id, max_clients) {
            eprintln!("feelgrasp serve: cannot serve a client: {e}");
        }
    }
    // Every session ends once its answers are written.
    let mut open = clients
        .open
        .lock()
        .map_err(|_| anyhow::anyhow!("client list broken"))?;
    while !open.is_empty() {
        open = clients
            .closed
            .wait(open)
            .map_err(|_| anyhow::anyhow!("client list broken"))?;
    }
    Ok(())
}

/// Starts serving one connection on a thread of its own, or turns it
/// away with a `busy` answer when `max_clients` are being served.
fn start_client(
    service: &Arc<Service>,
    clients: &Arc<Clients>,
    stream: TcpStream,
    id: u64,
    max_clients: usize,
) -> std::io::Result<()> {
    stream.set_nodelay(true)?;
    stream.set_write_timeout(Some(WRITE_TIMEOUT))?;
    {
        let mut open = clients.open.lock().map_err(|_| std::io::ErrorKind::Other)?;
        if open.len() >= max_clients {
            let busy = Failure::of(
                Kind::Busy,
                format!("{max_clients} clients are being served (--max-clients); try again later"),
            );
            let mut s = stream;
            let _ = writeln!(s, "{}", answer(&Value::Null, 0, &Err(busy)));
            return Ok(());
        }
        open.insert(id, stream.try_clone()?);
        if service.is_shutting_down() {
            let _ = stream.shutdown(Shutdown::Read);
        }
    }
    let output = stream.try_clone()?;
    let on_failure = stream.try_clone()?;
    let (service, registry) = (Arc::clone(service), Arc::clone(clients));
    let spawned = std::thread::Builder::new()
        .name(format!("serve-client-{id}"))
        .spawn(move || {
            run_session(&service, &stream, output, move || {
                let _ = on_failure.shutdown(Shutdown::Both);
            });
            let _ = stream.shutdown(Shutdown::Both);
            if let Ok(mut open) = registry.open.lock() {
                open.remove(&id);
                registry.closed.notify_all();
            }
        });
    if let Err(e) = spawned {
        // The closure, and the stream with it, is gone: forget the client.
        let _ = clients.open.lock().map(|mut open| open.remove(&id));
        return Err(e);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bare_port_is_on_localhost() {
        assert_eq!(address("7878").unwrap(), "127.0.0.1:7878".parse().unwrap());
        assert_eq!(address("[::1]:80").unwrap(), "[::1]:80".parse().unwrap());
        assert!(address("no port").is_err());
        let any: SocketAddr = "0.0.0.0:99".parse().unwrap();
        assert_eq!(wake_address(any), "127.0.0.1:99".parse().unwrap());
    }
}
