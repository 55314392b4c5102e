//! Serve a folder over HTTP on 127.0.0.1 with added latency, for trying
//! `volscope URL` and File → Open URL… on a local store, and for the
//! streaming bench (`scripts/bench-streaming`).
//!
//!     cargo run --release --example serve_store -- DIR [LATENCY_MS] [PORT]
//!
//! Prints the URL, then once a second the requests served and bytes sent
//! so far (`requests N bytes B`), until killed.

use volscope_testserve::{Faults, TestServer};

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(dir) = args.next() else {
        eprintln!("usage: serve_store DIR [LATENCY_MS] [PORT]");
        std::process::exit(2);
    };
    let latency_ms = args.next().and_then(|s| s.parse().ok()).unwrap_or(0);
    let port = args.next().and_then(|s| s.parse().ok()).unwrap_or(0);
    let server = TestServer::start_on(
        std::path::Path::new(&dir),
        Faults {
            latency_ms,
            ..Faults::default()
        },
        port,
    );
    println!("{}", server.url());
    loop {
        std::thread::sleep(std::time::Duration::from_secs(1));
        println!(
            "requests {} bytes {}",
            server.requests(),
            server.bytes_sent()
        );
    }
}
