//! What every front end (the command line, the Python module) shows the same way: a progress
//! bar of steps or runs, and an error with its causes.

/// A progress bar of `total` steps (or runs) labelled `what`, on stderr; indicatif draws it only
/// when stderr is a terminal.
pub fn progress_bar(total: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40.cyan/blue}] {percent:>3}% {elapsed_precise} ETA {eta_precise}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

/// A run's progress callback, (steps done, steps in all), drawing `bar`.
pub fn progress_callback(bar: indicatif::ProgressBar) -> Box<dyn FnMut(u64, u64)> {
    Box::new(move |done, total| {
        bar.set_length(total);
        bar.set_position(done);
        if done >= total {
            bar.finish_and_clear();
        }
    })
}

/// The message of an error and its causes, each once, joined by ": ". The library's errors name
/// their cause in their own message, so that `{}` alone says it all; contexts added on the way
/// do not.
pub fn error_message(error: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in error.chain() {
        let line = cause.to_string();
        if text.contains(&line) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&line);
    }
    text
}
