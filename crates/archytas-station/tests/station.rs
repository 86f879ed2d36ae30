//! The station without a browser: origin check, the real firmware under simavr through the
//! parser, and the latency / load figures (printed, not asserted against a time).
//!
//! `ARCHYTAS_STATION_LOAD_SECS` sets the 1 kHz load run (default 10 s; 60 for the issue's run).

use archytas_station::{start, Source, Station};
use futures_util::{SinkExt, StreamExt};
use serde_json::Value;
use serialport::{SerialPort, TTYPort};
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::Message;

fn pty_station() -> (TTYPort, Station, PathBuf) {
    let (master, slave) = TTYPort::pair().unwrap();
    let name = slave.name().unwrap();
    drop(slave);
    let st = start(
        Source::Serial {
            path: name.clone(),
            baud: 115_200,
        },
        "127.0.0.1:0".parse().unwrap(),
        None,
    )
    .unwrap();
    (master, st, name.into())
}

type Ws = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

async fn ws(st: &Station, origin: &str) -> Result<Ws, tokio_tungstenite::tungstenite::Error> {
    let mut req = format!("ws://{}/ws", st.addr).into_client_request().unwrap();
    req.headers_mut().insert("Origin", origin.parse().unwrap());
    tokio_tungstenite::connect_async(req).await.map(|(s, _)| s)
}

async fn next_json(s: &mut Ws) -> Value {
    loop {
        match s.next().await.expect("ws closed").unwrap() {
            Message::Text(t) => return serde_json::from_str(t.as_str()).unwrap(),
            _ => continue,
        }
    }
}

fn rt() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap()
}

#[test]
fn websocket_accepts_only_the_pages_origin() {
    let (mut master, st, _) = pty_station();
    let rt = rt();
    // The page sockets stay open until their commands are read from the port: closing a socket
    // with unread pushes in it resets the connection, which may drop a command still in flight.
    let _open = rt.block_on(async {
        for bad in ["http://evil.example", "http://localhost.evil.example:80", "null", ""] {
            let e = ws(&st, if bad.is_empty() { "x" } else { bad }).await;
            match e {
                Err(tokio_tungstenite::tungstenite::Error::Http(r)) => assert_eq!(r.status(), 403, "{bad}"),
                other => panic!("origin {bad}: {:?}", other.map(|_| ())),
            }
        }
        let port = st.addr.port();
        let mut open = Vec::new();
        for good in [format!("http://127.0.0.1:{port}"), format!("http://localhost:{port}")] {
            let mut s = ws(&st, &good).await.expect(&good);
            assert_eq!(next_json(&mut s).await["t"], "stats");
            // A command from the page reaches the port; a non-command is dropped.
            s.send(Message::Text(r#"{"cmd":"z"}"#.into())).await.unwrap();
            s.send(Message::Text(r#"{"cmd":"d"}"#.into())).await.unwrap();
            open.push(s);
        }
        open
    });
    master.set_timeout(Duration::from_millis(200)).unwrap();
    let mut got = Vec::new();
    let t0 = Instant::now();
    while got.len() < 2 && t0.elapsed() < Duration::from_secs(5) {
        let mut b = [0u8; 16];
        if let Ok(n) = std::io::Read::read(&mut master, &mut b) {
            got.extend_from_slice(&b[..n]);
        }
    }
    assert_eq!(got, b"dd");
}

#[test]
fn nonexistent_port_is_an_error_naming_it() {
    let e = start(
        Source::Serial {
            path: "/dev/archytas-no-such-port".into(),
            baud: 115_200,
        },
        "127.0.0.1:0".parse().unwrap(),
        None,
    )
    .err()
    .expect("must fail");
    assert_eq!(e.code, 2);
    assert!(e.message.contains("/dev/archytas-no-such-port"), "{}", e.message);
    // Busy: the station holds its port exclusively.
    let (_m, _st, name) = pty_station();
    std::thread::sleep(Duration::from_millis(100));
    let e = start(
        Source::Serial {
            path: name.display().to_string(),
            baud: 115_200,
        },
        "127.0.0.1:0".parse().unwrap(),
        None,
    )
    .err()
    .expect("busy port must fail");
    assert!(
        e.message.contains(&name.display().to_string()) && e.code == 2,
        "{}",
        e.message
    );
}

/// The real firmware ELF (ATmega328P) under simavr: every line it prints parses, the boot and
/// calibration messages arrive, `a` switches AN mode on.
#[test]
fn simulated_firmware_through_the_parser() {
    let mcu = archytas_firmware_sim::Mcu::Atmega328p;
    mcu.require_elf();
    let st = start(Source::Sim(mcu), "127.0.0.1:0".parse().unwrap(), None).unwrap();
    rt().block_on(async {
        let mut s = ws(&st, &format!("http://127.0.0.1:{}", st.addr.port())).await.unwrap();
        let (mut kinds, mut angs, mut an, mut sent) = (Vec::new(), 0, 0, false);
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(30) && an < 20 {
            let v = next_json(&mut s).await;
            match v["t"].as_str() {
                Some("msg") => kinds.push(v["text"].as_str().unwrap().to_string()),
                Some("ang") => {
                    angs += 1;
                    an += v["raw"].is_array() as usize;
                    if !sent {
                        s.send(Message::Text(r#"{"cmd":"a"}"#.into())).await.unwrap();
                        sent = true;
                    }
                }
                _ => {}
            }
        }
        let errors = st.hub.counters.errors.load(Ordering::Relaxed);
        let lines = st.hub.counters.lines.load(Ordering::Relaxed);
        eprintln!("simavr firmware: {lines} lines parsed, {errors} errors, {angs} !ANG frames, {an} in AN mode; messages {kinds:?}");
        assert_eq!(errors, 0);
        assert_eq!(kinds.first().map(String::as_str), Some("!BOOT:archytas"));
        assert!(kinds.iter().any(|k| k.starts_with("!CAL:ok,OFS:")), "{kinds:?}");
        assert!(an >= 20, "AN mode did not come on");
    });
}

fn ang_line(k: u64) -> String {
    // Yaw encodes k so that the newest sample is recognisable.
    format!("!ANG:1.00,-2.00,{:.2}\r\n", (k % 36000) as f64 / 100.0 - 180.0)
}

/// Line arrival → WebSocket frame, and a 1 kHz stream: figures printed.
#[test]
fn latency_and_load_figures() {
    let (mut master, st, _) = pty_station();
    let secs: u64 = std::env::var("ARCHYTAS_STATION_LOAD_SECS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10);
    rt().block_on(async {
        let mut s = ws(&st, &format!("http://127.0.0.1:{}", st.addr.port())).await.unwrap();
        while !st.hub.connected.load(Ordering::SeqCst) {
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        // Latency: one line at a time, 300 samples.
        let mut lat = Vec::new();
        for k in 0..300u64 {
            let want = st.hub.counters.lines.load(Ordering::Relaxed) + 1;
            let t = Instant::now();
            master.write_all(ang_line(k).as_bytes()).unwrap();
            loop {
                let v = next_json(&mut s).await;
                if v["t"] == "ang" && v["seq"].as_u64() == Some(want) {
                    break;
                }
            }
            lat.push(t.elapsed().as_secs_f64() * 1e3);
        }
        lat.sort_by(f64::total_cmp);
        let q = |p: f64| lat[((lat.len() - 1) as f64 * p) as usize];
        eprintln!(
            "latency line write -> WebSocket frame (pty, loopback), {} samples: median {:.3} ms, p90 {:.3} ms, max {:.3} ms",
            lat.len(),
            q(0.5),
            q(0.9),
            q(1.0)
        );

        // Load: 1 kHz for `secs` s, written from a thread paced by the clock.
        let base = st.hub.counters.lines.load(Ordering::Relaxed);
        let err0 = st.hub.counters.errors.load(Ordering::Relaxed);
        let n = secs * 1000;
        let mut m2 = master.try_clone_native().unwrap();
        let writer = std::thread::spawn(move || {
            let t0 = Instant::now();
            for k in 0..n {
                let due = t0 + Duration::from_micros(k * 1000);
                if let Some(d) = due.checked_duration_since(Instant::now()) {
                    std::thread::sleep(d);
                }
                m2.write_all(ang_line(k).as_bytes()).unwrap();
            }
            t0.elapsed().as_secs_f64()
        });
        let last_yaw = ((n - 1) % 36000) as f64 / 100.0 - 180.0;
        let mut frames = 0u64;
        let newest;
        let t0 = Instant::now();
        loop {
            let v = tokio::time::timeout(Duration::from_secs(5), next_json(&mut s)).await.expect("frames stopped");
            if v["t"] == "ang" {
                frames += 1;
                if v["seq"].as_u64() == Some(base + n) {
                    newest = v["rpy"][2].clone();
                    break;
                }
            }
            assert!(t0.elapsed() < Duration::from_secs(secs + 30));
        }
        let wrote = writer.join().unwrap();
        let lines = st.hub.counters.lines.load(Ordering::Relaxed) - base;
        let errors = st.hub.counters.errors.load(Ordering::Relaxed) - err0;
        eprintln!(
            "load: {n} lines at 1 kHz written in {wrote:.2} s; parsed {lines}, errors {errors}; {frames} frames reached the client, the last with yaw {newest} (sent {last_yaw:.2})"
        );
        assert_eq!((lines, errors), (n, 0), "lines dropped or garbled at the parser");
        // The newest sample: the last line's yaw (printed with two decimals).
        assert!((newest.as_f64().unwrap() - last_yaw).abs() < 1e-9, "{newest} vs {last_yaw}");
    });
}
