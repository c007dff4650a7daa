//! SIGINT (Ctrl-C) and SIGTERM (what Slurm, Kubernetes and `kill` send).
//!
//! Every command quits at once on the first signal, removing the temporary
//! files and folders it holds (`modelsight::output::remove_temporaries`):
//! its outputs are written whole or not at all, so nothing partial is left.
//! `run` instead stops gracefully on the first ([`graceful`]): it finishes
//! the frames in progress and writes `report.partial.json`, leaving a
//! previous complete `report.json` as it was; a second signal quits at
//! once. The exit code is 128 plus the signal's number (130 for SIGINT,
//! 143 for SIGTERM), as a shell reports a process killed by it.
//!
//! The handler itself only records the signal and wakes a watcher thread
//! (through a pipe: both async-signal-safe); the watcher does the rest.

use std::sync::atomic::{AtomicBool, AtomicI32, AtomicU32, Ordering};

/// Set on the first signal: long work checks it and stops.
static STOP: AtomicBool = AtomicBool::new(false);
/// The first signal's number.
static SIGNAL: AtomicI32 = AtomicI32::new(0);
/// Signals received.
static COUNT: AtomicU32 = AtomicU32::new(0);
/// The first signal stops work gracefully instead of quitting (`run`).
static GRACEFUL: AtomicBool = AtomicBool::new(false);
/// The pipe's write end, for the handler.
static PIPE: AtomicI32 = AtomicI32::new(-1);

/// What the command sets long work to watch.
pub fn stop_flag() -> &'static AtomicBool {
    &STOP
}

/// The exit code for a command stopped by the signal received (130 when
/// none was: an interrupted run without a signal does not happen).
pub fn exit_code() -> u8 {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => 130,
        s => (128 + s).clamp(0, 255) as u8,
    }
}

/// The first signal stops work gracefully: `on_first` says so on the
/// terminal; the command checks [`stop_flag`] and writes what it has.
pub fn graceful() {
    GRACEFUL.store(true, Ordering::SeqCst);
}

#[cfg(unix)]
extern "C" fn on_signal(signal: libc::c_int) {
    let _ = SIGNAL.compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst);
    COUNT.fetch_add(1, Ordering::SeqCst);
    STOP.store(true, Ordering::SeqCst);
    let fd = PIPE.load(Ordering::SeqCst);
    if fd >= 0 {
        let byte = 1u8;
        // SAFETY: write(2) is async-signal-safe; one byte from a live buffer.
        unsafe {
            libc::write(fd, (&byte as *const u8).cast(), 1);
        }
    }
}

/// Install the handlers and start the watcher. `on_first(words)` is told
/// what a graceful stop is doing, to print it.
pub fn install(on_first: fn(&str)) {
    #[cfg(unix)]
    {
        let mut fds = [0 as libc::c_int; 2];
        // SAFETY: pipe(2) fills the two descriptors of a live array.
        if unsafe { libc::pipe(fds.as_mut_ptr()) } != 0 {
            return;
        }
        PIPE.store(fds[1], Ordering::SeqCst);
        let read_end = fds[0];
        let watcher = std::thread::Builder::new()
            .name("signals".into())
            .spawn(move || watch(read_end, on_first));
        if watcher.is_err() {
            return;
        }
        for signal in [libc::SIGINT, libc::SIGTERM] {
            // SAFETY: installing a handler that only touches atomics and
            // write(2); SA_RESTART so interrupted reads and writes go on.
            unsafe {
                let mut action: libc::sigaction = std::mem::zeroed();
                action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as usize;
                action.sa_flags = libc::SA_RESTART;
                libc::sigemptyset(&mut action.sa_mask);
                libc::sigaction(signal, &action, std::ptr::null_mut());
            }
        }
    }
    #[cfg(not(unix))]
    let _ = on_first;
}

/// Wait for signals on the pipe and act on each.
#[cfg(unix)]
fn watch(read_end: libc::c_int, on_first: fn(&str)) {
    let mut seen = 0u32;
    loop {
        let mut byte = 0u8;
        // SAFETY: read(2) of one byte into a live buffer.
        let n = unsafe { libc::read(read_end, (&mut byte as *mut u8).cast(), 1) };
        if n <= 0 {
            if n < 0 && std::io::Error::last_os_error().kind() == std::io::ErrorKind::Interrupted {
                continue;
            }
            return;
        }
        seen += 1;
        let count = COUNT.load(Ordering::SeqCst).max(seen);
        if count == 1 && GRACEFUL.load(Ordering::SeqCst) {
            let name = match SIGNAL.load(Ordering::SeqCst) {
                libc::SIGTERM => "terminated",
                _ => "interrupted",
            };
            on_first(name);
            continue;
        }
        // Quit now: nothing partial is left behind.
        modelsight::output::remove_temporaries();
        std::process::exit(exit_code() as i32);
    }
}
