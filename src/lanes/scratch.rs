//! The per-thread column buffer of the CPU lane paths.

thread_local! {
    static SCRATCH: std::cell::Cell<Vec<u32>> = const { std::cell::Cell::new(Vec::new()) };
}

/// Run `f` on a buffer of `len` words that this thread reuses: a fresh allocation per task would
/// page-fault on every sub-block, and zeroing would cost a pass. Its contents are left over from
/// the last use: `f` must write every word before it reads one (the kernels' lane paths write
/// whole records).
pub fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [u32]) -> R) -> R {
    let mut buf = SCRATCH.take();
    if buf.len() < len {
        buf.resize(len, 0);
    }
    let r = f(&mut buf[..len]);
    SCRATCH.set(buf);
    r
}
