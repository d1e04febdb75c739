//! What `yamor` shows while it works: log lines (colour codes only on a terminal), the
//! supervisor's routine lines in the run's own log (`logs/supervisor.log`), and progress (the
//! indicatif bar on a terminal; without one, a plain line now and then).

use indicatif::{ProgressBar, ProgressStyle};
use std::fs::File;
use std::io::{IsTerminal, Write};
use std::path::Path;
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::thread::JoinHandle;
use std::time::Duration;
use tracing_subscriber::filter::{EnvFilter, Targets};
use tracing_subscriber::fmt::MakeWriter;
use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;
use tracing_subscriber::{Layer, fmt};

/// Whether stderr, where logs and progress go, is a terminal.
pub fn stderr_is_terminal() -> bool {
    std::io::stderr().is_terminal()
}

/// What stderr shows unless `YAMOR_LOG` says otherwise: info, but not the supervisor's routine
/// lines (every process start and exit; they go to the run's `logs/supervisor.log`) nor one line
/// per fitness evaluation (the progress shows those).
pub const DEFAULT_FILTER: &str = "info,launch::supervisor=warn,master_node::records=warn";

/// The file the supervisor's lines of the current run go to, once [`log_run_to`] opened it.
static RUN_LOG: Mutex<Option<File>> = Mutex::new(None);

/// Writes into [`RUN_LOG`]; drops the lines while no run log is open.
struct RunLog;

impl Write for RunLog {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match RUN_LOG.lock() {
            Ok(mut file) => match file.as_mut() {
                Some(f) => f.write(buf),
                None => Ok(buf.len()),
            },
            Err(_) => Ok(buf.len()),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match RUN_LOG.lock() {
            Ok(mut file) => file.as_mut().map_or(Ok(()), Write::flush),
            Err(_) => Ok(()),
        }
    }
}

impl<'a> MakeWriter<'a> for RunLog {
    type Writer = RunLog;

    fn make_writer(&'a self) -> RunLog {
        RunLog
    }
}

/// Sets up logging for the process: stderr gets `YAMOR_LOG`'s filter (else `default_filter`),
/// with colour codes only if it is a terminal; the run log gets the supervisor's lines.
pub fn init_logging(default_filter: &str) {
    let stderr = fmt::layer()
        .with_writer(std::io::stderr)
        .with_ansi(stderr_is_terminal())
        .with_filter(
            EnvFilter::try_from_env("YAMOR_LOG").unwrap_or_else(|_| EnvFilter::new(default_filter)),
        );
    let run_log = fmt::layer()
        .with_writer(RunLog)
        .with_ansi(false)
        .with_filter(Targets::new().with_target("launch::supervisor", tracing::Level::INFO));
    let _ = tracing_subscriber::registry()
        .with(stderr)
        .with(run_log)
        .try_init();
}

/// From now on the supervisor's log lines are appended to `path` (its folder is created).
pub fn log_run_to(path: &Path) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)?;
    if let Ok(mut slot) = RUN_LOG.lock() {
        *slot = Some(file);
    }
    Ok(())
}

/// When a plain progress line (no terminal) is printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlainEvery {
    /// Every this many fitness evaluations (the message's "N evaluations"), else every tenth of
    /// the bar's length.
    Evaluations(usize),
    /// Every tenth of the bar's length.
    Tenth,
    /// Whenever the message changes (e.g. a new generation).
    Message,
}

/// A progress display: the indicatif bar on a terminal, plain lines on stderr without one.
pub struct Progress {
    bar: ProgressBar,
    /// The plain lines' thread and the sender whose drop stops it at once (no sleep to wait out).
    plain: Option<(Sender<()>, JoinHandle<()>)>,
}

/// Evaluations between two plain progress lines of an optimisation.
pub const EVALUATIONS_PER_LINE: usize = 10;

impl Progress {
    /// A progress display titled `what` whose bar has the indicatif `template`.
    pub fn new(what: &str, template: &str, every: PlainEvery) -> Progress {
        let style =
            ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar());
        let bar = ProgressBar::new(0).with_style(style);
        if stderr_is_terminal() {
            return Progress { bar, plain: None };
        }
        // Without a terminal indicatif draws nothing; a thread prints its state now and then.
        let (done, stopped) = channel();
        let thread = {
            let (bar, what) = (bar.clone(), what.to_string());
            std::thread::spawn(move || plain_lines(&bar, &stopped, &what, every))
        };
        Progress {
            bar,
            plain: Some((done, thread)),
        }
    }

    /// The bar, for the code that advances it.
    pub fn bar(&self) -> &ProgressBar {
        &self.bar
    }

    /// Ends the display: the bar is cleared, the plain lines stop.
    pub fn finish(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        self.bar.finish_and_clear();
        if let Some((done, thread)) = self.plain.take() {
            drop(done);
            let _ = thread.join();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.stop();
    }
}

/// The evaluation count in a progress message ("... | 12 evaluations | ...").
pub fn evaluations_in(message: &str) -> Option<usize> {
    let before = &message[..message.find(" evaluations")?];
    before
        .rsplit(|c: char| !c.is_ascii_digit())
        .next()
        .and_then(|n| n.parse().ok())
}

/// How often the plain lines look at the bar.
const PLAIN_EVERY: Duration = Duration::from_millis(200);

fn plain_lines(bar: &ProgressBar, stopped: &Receiver<()>, what: &str, every: PlainEvery) {
    let mut last_evaluations = 0;
    let mut last_tenth = 0;
    let mut last_message = String::new();
    // The sender is dropped when the display finishes: the wait ends at once, not at the next
    // look (a 200 ms sleep here once added up to 0.2 s to every short `yamor sim`).
    while let Err(RecvTimeoutError::Timeout) = stopped.recv_timeout(PLAIN_EVERY) {
        let message = bar.message();
        let tenth = match bar.length() {
            Some(len) if len > 0 => bar.position().min(len) * 10 / len,
            _ => 0,
        };
        let line = match (every, evaluations_in(&message)) {
            (PlainEvery::Evaluations(n), Some(e)) => {
                let due = e / n.max(1) > last_evaluations / n.max(1);
                last_evaluations = e;
                due.then(|| format!("{what}: {message}"))
            }
            (PlainEvery::Message, _) => (message != last_message && !message.is_empty())
                .then(|| format!("{what}: {message}")),
            _ => (tenth > last_tenth).then(|| {
                let (pos, len) = (bar.position(), bar.length().unwrap_or(0));
                let tail = if message.is_empty() {
                    String::new()
                } else {
                    format!(" | {message}")
                };
                format!("{what}: {} % ({pos}/{len}){tail}", pos * 100 / len.max(1))
            }),
        };
        last_tenth = last_tenth.max(tenth);
        last_message = message;
        if let Some(line) = line {
            eprintln!("{line}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_evaluation_count_is_read_from_a_progress_message() {
        let message =
            "iteration 2 | 37 evaluations | last 0.012 m/s | best 0.030 m/s | 3.1 sim-min";
        assert_eq!(evaluations_in(message), Some(37));
        assert_eq!(evaluations_in("iteration 0 | 1 evaluations"), Some(1));
        assert_eq!(evaluations_in("generation 3"), None);
    }
}
