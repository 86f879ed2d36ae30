//! The binary's promises about resources and its own files, measured on the real process:
//! hostile inputs end in exit 2 with a short message and a small peak RSS (from `wait4`), a
//! log too large for the address space ends in exit 2 rather than an abort, an interrupted run
//! leaves neither output nor temporary file, and an output never replaces an input.

#![cfg(unix)]

use std::io::Write;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const HEADER: &str = "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,qw,qx,qy,qz,moving";

/// The binary under test; `ARCHYTAS_TEST_BIN` runs these tests against another build (to
/// check that they fail on one without the fixes).
fn bin() -> Command {
    Command::new(std::env::var_os("ARCHYTAS_TEST_BIN").unwrap_or(env!("CARGO_BIN_EXE_archytas").into()))
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("archytas-limits-{}-{}", name, std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// What one run of the binary did.
struct Ran {
    code: Option<i32>,
    signal: Option<i32>,
    stdout: String,
    stderr: String,
    /// Peak resident set size, KiB.
    max_rss_kib: i64,
}

/// Runs `cmd` with stdout and stderr to files in `dir`, and reaps it with `wait4` for its own
/// peak RSS (not that of other tests' children).
#[allow(clippy::zombie_processes)] // reaped by `wait4`, which std's `Child` does not know about
fn run(mut cmd: Command, dir: &Path) -> Ran {
    let (o, e) = (dir.join("stdout.txt"), dir.join("stderr.txt"));
    let child = cmd
        .stdout(std::fs::File::create(&o).unwrap())
        .stderr(std::fs::File::create(&e).unwrap())
        .stdin(Stdio::null())
        .spawn()
        .unwrap();
    let (status, rss) = wait4(child.id());
    let ran = Ran {
        code: libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status)),
        signal: libc::WIFSIGNALED(status).then(|| libc::WTERMSIG(status)),
        stdout: String::from_utf8_lossy(&std::fs::read(&o).unwrap()).into_owned(),
        stderr: String::from_utf8_lossy(&std::fs::read(&e).unwrap()).into_owned(),
        max_rss_kib: rss,
    };
    let _ = std::fs::remove_file(o);
    let _ = std::fs::remove_file(e);
    ran
}

fn wait4(pid: u32) -> (i32, i64) {
    let mut status = 0;
    // SAFETY: plain syscall on our own child, with valid out-pointers.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let r = unsafe { libc::wait4(pid as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(r, pid as libc::pid_t, "wait4");
    (status, usage.ru_maxrss as i64)
}

/// `members` gzip members of `member_bytes` NUL bytes each, concatenated (a multi-member gzip
/// the reader decodes as one stream): 1 GiB in about 1 MB of file.
fn nul_gzip(members: usize, member_bytes: usize) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    e.write_all(&vec![0u8; member_bytes]).unwrap();
    let one = e.finish().unwrap();
    one.repeat(members)
}

/// Peak RSS allowed for a refused hostile input, KiB (measured: ~4–5 MiB).
const SMALL_RSS_KIB: i64 = 32 * 1024;

#[test]
fn a_gigabyte_of_nul_bytes_in_a_gzip_is_refused_quickly_with_small_rss() {
    let d = tmpdir("nul");
    let log = d.join("nul.csv.gz");
    std::fs::write(&log, nul_gzip(1024, 1 << 20)).unwrap();
    assert!(std::fs::metadata(&log).unwrap().len() < 2 << 20);
    for sub in [&["eval"][..], &["calibrate"][..]] {
        let mut c = bin();
        c.args(sub).arg(&log);
        let r = run(c, &d);
        assert_eq!(r.code, Some(2), "{}", r.stderr);
        assert!(
            r.stderr.contains("nul.csv.gz:1:1: line longer than 65536 bytes"),
            "{}",
            r.stderr
        );
        assert!(r.stderr.len() < 400, "{} bytes of message", r.stderr.len());
        assert!(r.max_rss_kib < SMALL_RSS_KIB, "peak RSS {} KiB", r.max_rss_kib);
        assert!(r.stdout.is_empty());
    }
}

#[test]
fn two_64_mb_lines_of_commas_are_refused_with_small_rss() {
    let d = tmpdir("commas");
    let log = d.join("commas.csv");
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&log).unwrap());
        writeln!(f, "# frame: enu\n{HEADER}").unwrap();
        let block = vec![b','; 1 << 20];
        for _ in 0..2 {
            for _ in 0..64 {
                f.write_all(&block).unwrap();
            }
            f.write_all(b"\n").unwrap();
        }
    }
    let out = d.join("out.csv");
    let mut c = bin();
    c.args(["replay", "--filter", "quat", "--out"]).arg(&out).arg(&log);
    let r = run(c, &d);
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(
        r.stderr.contains("commas.csv:3:65537: line longer than 65536 bytes"),
        "{}",
        r.stderr
    );
    assert!(r.stderr.len() < 400, "{} bytes of message", r.stderr.len());
    assert!(r.max_rss_kib < SMALL_RSS_KIB, "peak RSS {} KiB", r.max_rss_kib);
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// The address-space limit of the run that must not abort, bytes.
const ADDRESS_SPACE: u64 = 100 << 20;

#[test]
fn a_log_larger_than_the_address_space_ends_in_exit_2_not_an_abort() {
    // 1.2 M valid rows (~50 MB of text) need ~150 MB of rows in memory: more than the 100 MiB
    // address space `eval` is given (its baseline is ~20 MiB).
    let d = tmpdir("big");
    let log = d.join("big.csv");
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&log).unwrap());
        writeln!(f, "# frame: enu\n# sample_period_s: 0.01\n{HEADER}").unwrap();
        for i in 0..1_200_000u32 {
            writeln!(f, "{i},0,0,0,0,0,9.8,20,0,40,1,0,0,0,1").unwrap();
        }
    }
    let mut c = bin();
    c.args(["eval", "--filter", "gyro"]).arg(&log);
    // SAFETY: setrlimit is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        c.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: ADDRESS_SPACE,
                rlim_max: ADDRESS_SPACE,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let r = run(c, &d);
    assert_eq!(r.signal, None, "killed by a signal: {}", r.stderr);
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(
        r.stderr.contains("big.csv:") && r.stderr.contains("out of memory holding"),
        "{}",
        r.stderr
    );
    assert!(r.stdout.is_empty());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sigint_during_the_write_leaves_no_output_and_no_temporary_file() {
    let d = tmpdir("sigint");
    // The log is a FIFO fed by this test: the run blocks mid-write, deterministically.
    let fifo = d.join("live.csv");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let out = d.join("est.csv");
    let child = bin()
        .args(["replay", "--filter", "quat", "--out"])
        .arg(&out)
        .arg(&fifo)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut feed = std::fs::OpenOptions::new().write(true).open(&fifo).unwrap();
    writeln!(feed, "# frame: enu\n# sample_period_s: 0.01\n{HEADER}").unwrap();
    for i in 0..2000 {
        writeln!(feed, "{},0,0,0,0,0,-9.8,20,0,40,1,0,0,0,1", i as f64 * 0.01).unwrap();
    }
    feed.flush().unwrap();
    let tmp = d.join(format!(".est.csv.tmp{}", child.id()));
    let mut waited = 0;
    while !tmp.exists() {
        std::thread::sleep(std::time::Duration::from_millis(10));
        waited += 1;
        assert!(waited < 1000, "no temporary file appeared");
    }
    // SAFETY: signalling our own child.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) }, 0);
    let o = child.wait_with_output().unwrap();
    drop(feed);
    assert_eq!(o.status.code(), Some(130), "{}", String::from_utf8_lossy(&o.stderr));
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, vec!["live.csv".to_string()], "left behind");
    let _ = std::fs::remove_dir_all(&d);
}

fn good_log(dir: &Path, name: &str) -> PathBuf {
    let p = dir.join(name);
    let mut text = format!("# frame: enu\n# sample_period_s: 0.01\n{HEADER}\n");
    for i in 0..200 {
        text += &format!("{},0.001,0,0,0,0,-9.8,20,0,40,1,0,0,0,1\n", i as f64 * 0.01);
    }
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn an_output_naming_an_input_or_its_metadata_is_refused_before_anything_is_written() {
    let d = tmpdir("alias");
    let log = good_log(&d, "trial.csv");
    let before = std::fs::read(&log).unwrap();
    let side = d.join("trial.json");
    std::fs::write(&side, "{\"source\": \"test\"}").unwrap();
    let side_before = std::fs::read(&side).unwrap();
    std::fs::hard_link(&log, d.join("hard.csv")).unwrap();
    std::os::unix::fs::symlink(&log, d.join("soft.csv")).unwrap();
    std::fs::create_dir_all(d.join("sub")).unwrap();
    let outs: Vec<(PathBuf, &str)> = vec![
        (log.clone(), "the input log"),
        (d.join("sub/../trial.csv"), "the input log"),
        (d.join("hard.csv"), "the input log"),
        (d.join("soft.csv"), "the input log"),
        (side.clone(), "the log's sidecar"),
        (d.join("trials.json"), "the logs' trials.json"),
    ];
    for (out, what) in &outs {
        for sub in ["replay", "calibrate"] {
            let mut c = bin();
            c.arg(sub).arg(&log).arg("--out").arg(out);
            if sub == "replay" {
                c.args(["--filter", "gyro"]);
            }
            let o = c.output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{sub} --out {}: {err}", out.display());
            assert!(
                err.contains(&format!("refusing to write the output onto {what}")),
                "{err}"
            );
            assert!(o.stdout.is_empty(), "{sub} printed before refusing");
        }
    }
    assert_eq!(std::fs::read(&log).unwrap(), before, "the log was changed");
    assert_eq!(std::fs::read(&side).unwrap(), side_before, "the sidecar was changed");
    assert!(!d.join("trials.json").exists());
    assert!(std::fs::read_dir(&d)
        .unwrap()
        .all(|e| !e.unwrap().file_name().to_string_lossy().contains(".tmp")));
    // Another name in the same directory is fine.
    let o = bin()
        .args(["replay", "--filter", "gyro", "--out"])
        .arg(d.join("est.csv"))
        .arg(&log)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&d);
}
