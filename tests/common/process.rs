//! Running the binary as a user does, with the validation layer on as in
//! every GPU test, with its exit, its output and its peak resident memory
//! (wait4).

use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What a finished run of the binary left.
pub struct Run {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
    /// Peak resident memory, in MiB.
    pub peak_mib: f64,
}

impl Run {
    pub fn failed_with(&self, want: &str) -> &Self {
        assert!(self.code.is_some_and(|c| c != 0), "succeeded or was killed ({:?}): {}", self.code, self.stderr);
        assert!(!self.stderr.contains("panicked"), "panicked: {}", self.stderr);
        assert_eq!(self.stderr.trim_end().lines().count(), 1, "not one line: {}", self.stderr);
        assert!(self.stderr.contains(want), "{:?} does not say {want:?}", self.stderr);
        self
    }

    pub fn succeeded(&self) -> &Self {
        assert_eq!(self.code, Some(0), "{}{}", self.stdout, self.stderr);
        assert!(!self.stderr.contains("panicked"), "panicked: {}", self.stderr);
        self
    }

    pub fn under_mib(&self, bound: f64) -> &Self {
        eprintln!("peak RSS {:.0} MiB (bound {bound} MiB): {}", self.peak_mib, self.stderr.trim_end());
        assert!(self.peak_mib < bound, "peak RSS {:.0} MiB, bound {bound} MiB", self.peak_mib);
        self
    }
}

/// Runs `program args` with the validation layer on for the binary it
/// starts (FIBERPENCIL_VALIDATION=1), killed after `timeout` (a hang fails the test);
/// stdout closed at once when `close_stdout`. The peak counts the memory
/// this process had when it spawned the child (Linux counts the parent's
/// pages up to exec), so the tests keep this process small; a test that
/// panicked before (its backtrace loads debug info) can inflate it.
pub fn run_with(program: &str, args: &[&str], env: &[(&str, &str)], close_stdout: bool, timeout: Duration) -> Run {
    let mut command = Command::new(program);
    command.args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).stdin(Stdio::null());
    command.env("FIBERPENCIL_VALIDATION", "1");
    for (k, v) in env {
        command.env(k, v);
    }
    // Reaped by wait4 below (which also gives its peak memory), not by Child::wait.
    #[allow(clippy::zombie_processes)]
    let mut child = command.spawn().unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let out = std::thread::spawn(move || {
        let mut s = String::new();
        if !close_stdout {
            let _ = stdout.read_to_string(&mut s);
        }
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let started = Instant::now();
    let pid = child.id() as libc::pid_t;
    let (status, usage) = loop {
        let mut status = 0;
        // SAFETY: a zeroed rusage is a valid value for wait4 to fill.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        // SAFETY: `pid` is our child, not yet reaped; the pointers are to live locals.
        let done = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        if done == pid {
            break (status, usage);
        }
        if started.elapsed() > timeout {
            let _ = child.kill();
            panic!("{program} {args:?} hung for {timeout:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    Run {
        code: libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status)),
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
        peak_mib: usage.ru_maxrss as f64 / 1024.0,
    }
}

/// `fiberpencil ARGS`, this build's, as `run_with` runs it, killed after two minutes.
pub fn fiberpencil(args: &[&str]) -> Run {
    run_with(env!("CARGO_BIN_EXE_fiberpencil"), args, &[], false, Duration::from_secs(120))
}

/// `render FIBERS FLAGS --size 64x64 -o OUT --overwrite`, which must
/// succeed: its peak RSS, beside one with other FLAGS.
pub fn render_64(fibers: &std::path::Path, out: &std::path::Path, flags: &[&str]) -> Run {
    let (fibers, out) = (fibers.to_str().unwrap(), out.to_str().unwrap());
    let run = fiberpencil(&[&["render", fibers][..], flags, &["--size", "64x64", "--overwrite", "-o", out]].concat());
    run.succeeded();
    run
}
