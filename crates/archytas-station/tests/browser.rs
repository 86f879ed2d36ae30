//! The station page in a real browser: headless Chromium driven through chromedriver
//! (fantoccini), fed through a pseudo-terminal pair as if it were the board's serial port.
//!
//! - the page loads with no console error;
//! - a stream of `!ANG:` lines turns the model: the transform the page applies is read back,
//!   and the model's screenshot region changes by a 90° yaw;
//! - a command button writes its byte to the port;
//! - the port vanishing shows as disconnected, a new port at the same path resumes.
//!
//! Screenshots: `target/station-screenshots/`. Needs `/usr/bin/chromium` and
//! `/usr/bin/chromedriver` (Debian `chromium chromium-driver`): without them the test says so
//! and returns, unless `ARCHYTAS_REQUIRE_BROWSER=1` (CI), where it fails.

use archytas_station::{start, Source};
use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{json, Value};
use serialport::{SerialPort, TTYPort};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

const CHROMIUM: &str = "/usr/bin/chromium";
const CHROMEDRIVER: &str = "/usr/bin/chromedriver";

struct Kill(Child);
impl Drop for Kill {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn shots_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/station-screenshots");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A pty pair whose slave is reachable at `link` (re-pointed for each new pair).
fn new_port(link: &Path) -> TTYPort {
    let (master, slave) = TTYPort::pair().expect("pty pair");
    let name = slave.name().unwrap();
    drop(slave);
    let _ = std::fs::remove_file(link);
    std::os::unix::fs::symlink(name, link).unwrap();
    master
}

fn send(master: &mut TTYPort, line: &str) {
    master.write_all(line.as_bytes()).unwrap();
    master.flush().unwrap();
}

async fn js(c: &Client, script: &str) -> Value {
    c.execute(script, vec![]).await.expect(script)
}

/// Polls `script` until `ok` holds (panics after 10 s, with the last value).
async fn wait_js(c: &Client, script: &str, ok: impl Fn(&Value) -> bool) -> Value {
    let t0 = Instant::now();
    loop {
        let v = js(c, script).await;
        if ok(&v) {
            return v;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "timed out on `{script}`: last {v}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Whether `v` is an array of these numbers (to 1e-9: the page has the printed decimals).
fn same(v: &Value, want: &[f64]) -> bool {
    v.as_array().is_some_and(|a| {
        a.len() == want.len()
            && a.iter()
                .zip(want)
                .all(|(x, w)| x.as_f64().is_some_and(|x| (x - w).abs() < 1e-9))
    })
}

fn decode(png_bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::Cursor::new(png_bytes));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let ch = info.color_type.samples();
    let rgb = buf.chunks(ch).flat_map(|p| [p[0], p[1], p[2]]).collect();
    (info.width, info.height, rgb)
}

/// Fraction of pixels differing by more than 24 in some channel.
fn changed(a: &[u8], b: &[u8]) -> f64 {
    let n = a.len().min(b.len()) / 3;
    let d = (0..n)
        .filter(|&i| (0..3).any(|k| a[3 * i + k].abs_diff(b[3 * i + k]) > 24))
        .count();
    d as f64 / n as f64
}

async fn shot(c: &Client, id: &str, name: &str) -> Vec<u8> {
    let png = c.find(Locator::Id(id)).await.unwrap().screenshot().await.unwrap();
    std::fs::write(shots_dir().join(name), &png).unwrap();
    png
}

/// The browser's console log through chromedriver's log endpoint (raw HTTP: fantoccini has no
/// call for it).
fn console_log(driver_port: u16, session: &str) -> Vec<Value> {
    let body = r#"{"type":"browser"}"#;
    for path in [format!("/session/{session}/se/log"), format!("/session/{session}/log")] {
        let mut s = std::net::TcpStream::connect(("127.0.0.1", driver_port)).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
        write!(
            s,
            "POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
            body.len()
        )
        .unwrap();
        // Read until the JSON body is complete (chromedriver may keep the connection open).
        let mut raw = Vec::new();
        let mut chunk = [0u8; 65536];
        while let Ok(n) = s.read(&mut chunk) {
            if n == 0 {
                break;
            }
            raw.extend_from_slice(&chunk[..n]);
            let text = String::from_utf8_lossy(&raw);
            if let (Some(i), Some(len)) = (text.find("\r\n\r\n"), content_length(&text)) {
                if raw.len() >= i + 4 + len {
                    break;
                }
            }
        }
        let resp = String::from_utf8_lossy(&raw).into_owned();
        if let Some(i) = resp.find("\r\n\r\n") {
            let b = &resp[i + 4..];
            let b = b.find('{').map(|j| &b[j..b.rfind('}').unwrap() + 1]).unwrap_or("");
            if let Ok(v) = serde_json::from_str::<Value>(b) {
                if let Some(a) = v["value"].as_array() {
                    return a.clone();
                }
            }
        }
    }
    panic!("chromedriver gave no browser log");
}

fn content_length(head: &str) -> Option<usize> {
    head.lines()
        .find_map(|l| {
            l.to_ascii_lowercase()
                .strip_prefix("content-length:")
                .map(|v| v.trim().to_string())
        })
        .and_then(|v| v.parse().ok())
}

fn read_byte(master: &mut TTYPort, want: u8) -> bool {
    master.set_timeout(Duration::from_millis(100)).unwrap();
    let t0 = Instant::now();
    let mut b = [0u8; 64];
    while t0.elapsed() < Duration::from_secs(5) {
        if let Ok(n) = master.read(&mut b) {
            if b[..n].contains(&want) {
                return true;
            }
        }
    }
    false
}

#[test]
fn page_in_headless_chromium() {
    if !Path::new(CHROMIUM).exists() || !Path::new(CHROMEDRIVER).exists() {
        let msg = format!("SKIPPED: {CHROMIUM} or {CHROMEDRIVER} missing (apt-get install chromium chromium-driver)");
        assert!(std::env::var_os("ARCHYTAS_REQUIRE_BROWSER").is_none(), "{msg}");
        eprintln!("{msg}");
        return;
    }
    let dport = free_port();
    let _driver = Kill(
        Command::new(CHROMEDRIVER)
            .arg(format!("--port={dport}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let t0 = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", dport)).is_err() {
        assert!(t0.elapsed() < Duration::from_secs(20), "chromedriver did not start");
        std::thread::sleep(Duration::from_millis(50));
    }
    let dir = std::env::temp_dir().join(format!("archytas-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let c = rt.block_on(session(&dir, dport));
    // The pty is made after Chromium started: its master fd must not leak into the browser
    // (it would keep the port alive after the test closes it).
    let link = dir.join("tty");
    let master = new_port(&link);
    let st = start(
        Source::Serial {
            path: link.display().to_string(),
            baud: 115_200,
        },
        "127.0.0.1:0".parse().unwrap(),
        None,
    )
    .expect("station");

    rt.block_on(drive(c, &st, master, &link, dport));
    let _ = std::fs::remove_dir_all(&dir);
}

async fn session(dir: &Path, dport: u16) -> Client {
    let profile = dir.join("profile");
    let mut caps = serde_json::Map::new();
    caps.insert(
        "goog:chromeOptions".into(),
        json!({
            "binary": CHROMIUM,
            "args": ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                     "--disable-background-networking", "--disable-component-update", "--disable-sync",
                     "--window-size=1300,1100", format!("--user-data-dir={}", profile.display())],
        }),
    );
    caps.insert("goog:loggingPrefs".into(), json!({ "browser": "ALL" }));
    let c = ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
        .capabilities(caps)
        .connect(&format!("http://127.0.0.1:{dport}"))
        .await
        .expect("webdriver session");
    c
}

async fn drive(c: Client, st: &archytas_station::Station, mut master: TTYPort, link: &Path, dport: u16) {
    let session = c.session_id().await.unwrap().unwrap();

    // Loads, connects, no console error.
    c.goto(&st.url).await.unwrap();
    wait_js(&c, "return window.station && window.station.connected", |v| {
        v == &json!(true)
    })
    .await;
    for _ in 0..5 {
        send(&mut master, "!ANG:0.00,0.00,0.00\r\n");
    }
    wait_js(&c, "return window.station.rpy", |v| same(v, &[0.0, 0.0, 0.0])).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let before = shot(&c, "model", "model-yaw0.png").await;
    let r0 = wait_js(&c, "return document.getElementById('model').dataset.transform", |v| {
        v.is_string()
    })
    .await;
    let r0: Value = serde_json::from_str(r0.as_str().unwrap()).unwrap();
    let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    assert!((0..3).all(|i| same(&r0[i], &eye[i])), "{r0}");

    // A 90° yaw: body x (forward) now points east.
    send(&mut master, "!ANG:0.00,0.00,90.00,ST:8\r\n");
    wait_js(&c, "return window.station.rpy", |v| same(v, &[0.0, 0.0, 90.0])).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let r1 = js(&c, "return document.getElementById('model').dataset.transform").await;
    let r1: Value = serde_json::from_str(r1.as_str().unwrap()).unwrap();
    let m = |i: usize, j: usize| r1[i][j].as_f64().unwrap();
    assert!(
        (m(1, 0) - 1.0).abs() < 1e-3 && m(0, 0).abs() < 1e-3 && (m(0, 1) + 1.0).abs() < 1e-3,
        "{r1}"
    );
    let after = shot(&c, "model", "model-yaw90.png").await;
    let (w0, h0, a) = decode(&before);
    let (w1, h1, b) = decode(&after);
    assert_eq!((w0, h0), (w1, h1));
    let frac = changed(&a, &b);
    eprintln!(
        "model region: {w0}x{h0} px, {:.1} % of pixels changed by the 90° yaw",
        100.0 * frac
    );
    assert!(frac > 0.02, "the model did not visibly turn ({frac})");
    // The same frame twice: the picture is stable (the change above is the yaw).
    let again = shot(&c, "model", "model-yaw90-again.png").await;
    assert!(changed(&b, &decode(&again).2) < 0.002);
    let status = js(&c, "return document.querySelector('#status span.set').textContent").await;
    assert_eq!(status, json!("sample rejected"));

    // Buttons write their byte.
    c.find(Locator::Id("btn-an")).await.unwrap().click().await.unwrap();
    assert!(read_byte(&mut master, b'a'), "AN button: no `a` on the port");
    c.find(Locator::Id("btn-cal")).await.unwrap().click().await.unwrap();
    assert!(read_byte(&mut master, b'c'), "calibration button: no `c` on the port");
    send(
        &mut master,
        "!MAGCAL:start, turn the board in all directions, then send c\r\n",
    );
    send(
        &mut master,
        "!ANG:1.00,2.00,3.00,AN:1,2,3,4,5,-250,-300,10,200,DT:20000\r\n",
    );
    send(
        &mut master,
        "!ANG:1.00,2.00,3.00,AN:1,2,3,4,5,-250,300,-10,-200,DT:20000\r\n",
    );
    wait_js(&c, "return document.getElementById('magcal-bars').textContent", |v| {
        v.as_str().unwrap_or("").contains("x span 600")
    })
    .await;
    shot(&c, "controls", "controls-magcal.png").await;
    let full = c.screenshot().await.unwrap();
    std::fs::write(shots_dir().join("page-connected.png"), full).unwrap();

    // The port vanishes: disconnected. A new one at the same path: resumes.
    drop(master);
    wait_js(&c, "return document.getElementById('conn').textContent", |v| {
        v == &json!("disconnected")
    })
    .await;
    assert!(!st.hub.connected.load(Ordering::SeqCst));
    let full = c.screenshot().await.unwrap();
    std::fs::write(shots_dir().join("page-disconnected.png"), full).unwrap();
    let mut master = new_port(link);
    let t0 = Instant::now();
    while !st.hub.connected.load(Ordering::SeqCst) {
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "station did not reopen the port"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    for _ in 0..3 {
        send(&mut master, "!ANG:10.00,-20.00,45.00\r\n");
    }
    wait_js(&c, "return window.station.rpy", |v| same(v, &[10.0, -20.0, 45.0])).await;
    wait_js(&c, "return document.getElementById('conn').textContent", |v| {
        v == &json!("connected")
    })
    .await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let full = c.screenshot().await.unwrap();
    std::fs::write(shots_dir().join("page-reconnected.png"), full).unwrap();

    // 2 s at 1 kHz: the page ends on the newest sample.
    let mut m2 = master.try_clone_native().unwrap();
    let burst = std::thread::spawn(move || {
        let t0 = Instant::now();
        for k in 0..2000u64 {
            let due = t0 + Duration::from_micros(k * 1000);
            if let Some(d) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(d);
            }
            let yaw = (k % 3600) as f64 / 10.0 - 180.0;
            m2.write_all(format!("!ANG:5.00,-5.00,{yaw:.2}\r\n").as_bytes())
                .unwrap();
        }
    });
    burst.join().unwrap();
    let last_yaw = 1999.0 / 10.0 - 180.0;
    wait_js(&c, "return window.station.rpy", |v| same(v, &[5.0, -5.0, last_yaw])).await;
    let frames = js(&c, "return window.station.frames").await;
    eprintln!("1 kHz burst: 2000 lines, the page received {frames} frames in all and shows the last sample");
    assert_eq!(st.hub.counters.errors.load(Ordering::Relaxed), 0);
    drop(master);

    // A probe message proves the log is really read (an empty log would pass vacuously).
    js(&c, "console.warn('archytas-log-probe'); return 0").await;
    let log = console_log(dport, &session);
    assert!(
        log.iter()
            .any(|e| e["message"].as_str().unwrap_or("").contains("archytas-log-probe")),
        "{log:?}"
    );
    let errors: Vec<_> = log.iter().filter(|e| e["level"] == "SEVERE").collect();
    std::fs::write(
        shots_dir().join("console.json"),
        serde_json::to_string_pretty(&log).unwrap(),
    )
    .unwrap();
    eprintln!("browser console: {} entries, {} errors", log.len(), errors.len());
    assert!(errors.is_empty(), "console errors: {errors:?}");
    c.close().await.unwrap();
}
