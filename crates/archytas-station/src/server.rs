//! The local web server: the embedded page and a WebSocket (`/ws`) that pushes frames and
//! takes commands, accepted only from the page's own origin.

use crate::hub::Hub;
use archytas_protocol::Command;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::State;
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use std::net::SocketAddr;
use std::sync::Arc;
use tokio::sync::broadcast::error::RecvError;

const INDEX: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const STYLE: &str = include_str!("../assets/style.css");

#[derive(Clone)]
struct AppState {
    hub: Arc<Hub>,
    addr: SocketAddr,
}

/// The origins a WebSocket upgrade may come from: the page served at `addr` (by IP, or as
/// `localhost` when bound to loopback). Not the `Host` header: a DNS-rebinding page would
/// send a matching one.
pub fn allowed_origin(addr: SocketAddr, origin: &str) -> bool {
    let port = addr.port();
    let ip = addr.ip();
    let mut ok = vec![format!("http://{}", SocketAddr::new(ip, port))];
    if ip.is_loopback() || ip.is_unspecified() {
        ok.push(format!("http://localhost:{port}"));
        ok.push(format!("http://127.0.0.1:{port}"));
        ok.push(format!("http://[::1]:{port}"));
    }
    ok.iter().any(|o| o == origin)
}

/// The router for `hub`, served at `addr`.
pub fn router(hub: Arc<Hub>, addr: SocketAddr) -> Router {
    Router::new()
        .route("/", get(|| async { Html(INDEX) }))
        .route(
            "/app.js",
            get(|| async { ([(header::CONTENT_TYPE, "text/javascript; charset=utf-8")], APP_JS) }),
        )
        .route(
            "/style.css",
            get(|| async { ([(header::CONTENT_TYPE, "text/css; charset=utf-8")], STYLE) }),
        )
        .route("/favicon.ico", get(|| async { StatusCode::NO_CONTENT }))
        .route("/ws", get(ws))
        .with_state(AppState { hub, addr })
}

async fn ws(State(st): State<AppState>, headers: HeaderMap, up: WebSocketUpgrade) -> Response {
    let origin = headers.get(header::ORIGIN).and_then(|v| v.to_str().ok()).unwrap_or("");
    if !allowed_origin(st.addr, origin) {
        return (StatusCode::FORBIDDEN, format!("origin `{origin}` not allowed")).into_response();
    }
    up.on_upgrade(move |s| client(s, st.hub))
}

async fn client(mut sock: WebSocket, hub: Arc<Hub>) {
    let mut rx = hub.frames.subscribe();
    for f in hub.snapshot() {
        if sock.send(Message::Text(f.as_ref().into())).await.is_err() {
            return;
        }
    }
    let mut tick = tokio::time::interval(std::time::Duration::from_millis(200));
    loop {
        tokio::select! {
            f = rx.recv() => match f {
                Ok(f) => {
                    if sock.send(Message::Text(f.as_ref().into())).await.is_err() {
                        return;
                    }
                }
                // A slow page skips to the newest frames.
                Err(RecvError::Lagged(_)) => {}
                Err(RecvError::Closed) => return,
            },
            _ = tick.tick() => {
                if sock.send(Message::Text(hub.stats().to_string().into())).await.is_err() {
                    return;
                }
            }
            m = sock.recv() => match m {
                Some(Ok(Message::Text(t))) => {
                    // `{"cmd":"a"}`: only the protocol's command bytes are passed on.
                    let v: serde_json::Value = serde_json::from_str(t.as_str()).unwrap_or_default();
                    if let Some(c) = v["cmd"].as_str().and_then(|s| (s.len() == 1).then(|| s.as_bytes()[0])).and_then(Command::from_byte) {
                        let _ = hub.commands.lock().unwrap().send(c.byte());
                    }
                }
                Some(Ok(_)) => {}
                _ => return,
            }
        }
    }
}
