//! `mgr watch` end to end: a program edited under a running watcher rewrites its outputs, a
//! broken edit prints a diagnostic while the preview keeps serving, and the page in headless
//! Chromium shows the new picture.

use crate::common;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use common::browser;

/// A running `mgr watch` and the lines it prints on stderr.
struct Watching {
    child: Child,
    lines: mpsc::Receiver<String>,
    seen: Vec<String>,
}

impl Watching {
    fn start(dir: &Path, serve: bool) -> Watching {
        let mut args = vec!["watch", "prog.mgr", "--out", "out"];
        if serve {
            args.extend(["--serve", "127.0.0.1:0"]);
        }
        let mut child = Command::new(env!("CARGO_BIN_EXE_mgr"))
            .args(&args)
            .current_dir(dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("mgr watch starts");
        let stderr = child.stderr.take().expect("stderr");
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                let _ = tx.send(line);
            }
        });
        Watching {
            child,
            lines,
            seen: Vec::new(),
        }
    }

    /// Wait for a line containing `what`; returns it.
    fn wait_for(&mut self, what: &str) -> String {
        let deadline = Instant::now() + Duration::from_secs(60);
        while Instant::now() < deadline {
            if let Ok(line) = self.lines.recv_timeout(Duration::from_millis(200)) {
                self.seen.push(line.clone());
                if line.contains(what) {
                    return line;
                }
            }
        }
        panic!("no line with `{what}`; saw:\n{}", self.seen.join("\n"));
    }

    fn address(&mut self) -> String {
        let line = self.wait_for("serving the preview at http://");
        line.rsplit("http://")
            .next()
            .expect("address")
            .trim_end_matches('/')
            .to_string()
    }
}

impl Drop for Watching {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mgr-watch-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Replace a file the way editors do: write beside it, then rename over it.
fn save(path: &Path, text: &str) {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).expect("write");
    std::fs::rename(&tmp, path).expect("rename");
}

fn get(addr: &str, path: &str) -> String {
    let mut s = TcpStream::connect(addr).expect("the preview answers");
    write!(s, "GET {path} HTTP/1.1\r\nHost: x\r\n\r\n").expect("request");
    let mut body = String::new();
    s.read_to_string(&mut body).expect("response");
    body
}

#[test]
fn edits_rewrite_the_outputs_and_a_broken_edit_keeps_serving() {
    let dir = temp_dir("edits");
    std::fs::write(dir.join("parts.mgr"), "let r = 10\n").expect("write");
    save(
        &dir.join("prog.mgr"),
        "use \"parts.mgr\"\nemit circle((0, 0), r) as \"c\"\nemit segment((0, 0), (5, 0)) as \"s\"\n",
    );
    let mut w = Watching::start(&dir, true);
    let addr = w.address();
    w.wait_for("run 1: 2 picture(s) changed");
    let first = std::fs::read_to_string(dir.join("out/c.svg")).expect("c.svg");
    let s_time = std::fs::metadata(dir.join("out/s.svg"))
        .and_then(|m| m.modified())
        .expect("s");

    // A file the program uses changes: the circle is redrawn, the segment is left alone.
    save(&dir.join("parts.mgr"), "let r = 20\n");
    w.wait_for("run 2: 1 picture(s) changed");
    let second = std::fs::read_to_string(dir.join("out/c.svg")).expect("c.svg");
    assert_ne!(first, second);
    let s_again = std::fs::metadata(dir.join("out/s.svg"))
        .and_then(|m| m.modified())
        .expect("s");
    assert_eq!(s_time, s_again, "an unchanged output is not rewritten");

    // A broken edit: a diagnostic with its code, the outputs as they were, the page still up
    // and showing the error.
    save(&dir.join("prog.mgr"), "emit circle((0, 0), \n");
    w.wait_for("mgr::syntax::");
    w.wait_for("run 3: 1 error(s)");
    assert_eq!(
        std::fs::read_to_string(dir.join("out/c.svg")).expect("c.svg"),
        second
    );
    let state = get(&addr, "/state");
    assert!(state.starts_with("HTTP/1.1 200 OK"), "{state}");
    assert!(
        state.contains("mgr::syntax::") && state.contains("\"c.svg\""),
        "{state}"
    );
    assert!(get(&addr, "/").contains("<title>mgr watch</title>"));
    assert!(get(&addr, "/files/c.svg").contains("<svg"));
    assert!(get(&addr, "/files/..%2Fprog.mgr").starts_with("HTTP/1.1 404"));

    // Fixed again: the program runs and a new picture is written.
    save(&dir.join("prog.mgr"), "emit circle((0, 0), 5) as \"c\"\n");
    w.wait_for("run 4: 1 picture(s) changed");
    drop(w);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_non_loopback_address_is_refused_with_a_code() {
    let dir = temp_dir("refused");
    std::fs::write(dir.join("prog.mgr"), "emit circle((0, 0), 1)\n").expect("write");
    let out = Command::new(env!("CARGO_BIN_EXE_mgr"))
        .args([
            "watch",
            "prog.mgr",
            "--out",
            "out",
            "--serve",
            "0.0.0.0:8123",
        ])
        .current_dir(&dir)
        .output()
        .expect("mgr runs");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("mgr::watch::not-loopback"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_page_shows_a_new_picture_after_an_edit() {
    if !browser::available() {
        return;
    }
    let dir = temp_dir("page");
    save(
        &dir.join("prog.mgr"),
        "emit circle((0, 0), 10) as \"first\"\n",
    );
    let mut w = Watching::start(&dir, true);
    let addr = w.address();
    w.wait_for("run 1:");
    let mut node = Command::new("node")
        .arg(browser::dir().join("watch.mjs"))
        .arg(format!("http://{addr}/"))
        .current_dir(browser::dir())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("node runs");
    let mut out = BufReader::new(node.stdout.take().expect("stdout"));
    let mut ready = String::new();
    out.read_line(&mut ready)
        .expect("the script says it is ready");
    assert!(ready.contains("\"pictures\":[\"first.svg\"]"), "{ready}");

    save(
        &dir.join("prog.mgr"),
        "emit circle((0, 0), 10) as \"first\"\nemit polygon([(0, 0), (10, 0), (5, 8)]) as \"second\"\n",
    );
    w.wait_for("run 2:");
    writeln!(node.stdin.take().expect("stdin")).expect("go on");
    let mut result = String::new();
    out.read_to_string(&mut result).expect("result");
    assert!(node.wait().expect("node ends").success(), "{result}");
    // The new picture appeared, loaded, after the first; the unchanged one was not refetched.
    assert!(
        result.contains("\"names\":[\"first.svg\",\"second.svg\"]"),
        "{result}"
    );
    assert!(result.contains("\"secondLoaded\":true"), "{result}");
    assert!(result.contains("\"firstVersion\":\"1\""), "{result}");
    drop(w);
    let _ = std::fs::remove_dir_all(&dir);
}
