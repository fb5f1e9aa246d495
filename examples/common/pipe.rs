//! A closed pipe ends an example quietly, as a Unix tool does (`throw_at … | head`): printing
//! to a reader that has gone panics in Rust's `println!`, which is no error of the user's.

/// From now on a write to a closed stdout or stderr exits with status 0 instead of a panic.
pub(crate) fn exit_quietly_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.starts_with("failed printing to std") && message.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

/// `result` with a write to a closed pipe taken as the end of the output (`Ok`), for examples
/// that write with `writeln!` and pass its errors on.
#[allow(dead_code)] // not every example writes with `writeln!`
pub(crate) fn ended_by_closed_pipe(result: anyhow::Result<()>) -> anyhow::Result<()> {
    match result {
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            Ok(())
        }
        other => other,
    }
}
