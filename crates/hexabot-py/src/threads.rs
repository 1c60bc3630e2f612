//! Large batches split over the machine's cores: contiguous ranges of rows, one scoped
//! thread each. Each row's result depends on that row alone (the library's batch kernels
//! and per-row functions carry nothing from one row to the next, and every instruction
//! set gives the same bits), so a split changes no bit of any result, only who computes it.

use std::ops::Range;
use std::sync::OnceLock;

/// The threads a batch may use: `HEXABOT_THREADS` when it is a positive whole number
/// (read once per process), else the cores this process may run on.
fn threads() -> usize {
    static THREADS: OnceLock<usize> = OnceLock::new();
    *THREADS.get_or_init(|| {
        std::env::var("HEXABOT_THREADS")
            .ok()
            .and_then(|v| v.trim().parse::<usize>().ok())
            .filter(|&n| n > 0)
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
    })
}

/// Rows `0..n` in contiguous ranges, one per thread, each at least `min_rows` long (a
/// thread costs tens of µs to start) and, except the last, a multiple of `align` rows.
pub fn ranges(n: usize, min_rows: usize, align: usize) -> Vec<Range<usize>> {
    let pieces = threads().min(n / min_rows.max(1)).max(1);
    let align = align.max(1);
    let step = n.div_ceil(pieces).div_ceil(align) * align;
    let mut out = Vec::with_capacity(pieces);
    let mut lo = 0;
    while lo < n {
        let hi = (lo + step).min(n);
        out.push(lo..hi);
        lo = hi;
    }
    if out.is_empty() {
        out.push(0..0);
    }
    out
}

/// `data` (rows of `width` values) cut at `ranges`, in order.
pub fn split_mut<'a, T>(mut data: &'a mut [T], ranges: &[Range<usize>], width: usize) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(ranges.len());
    for r in ranges {
        let at = (r.len() * width).min(data.len());
        let (head, tail) = std::mem::take(&mut data).split_at_mut(at);
        out.push(head);
        data = tail;
    }
    out
}

/// Run `work` on every piece, the first on this thread and each other in a scoped one;
/// the error of the first failing piece in order, as a loop over the pieces would give.
pub fn run<P: Send, E: Send>(pieces: Vec<P>, work: impl Fn(P) -> Result<(), E> + Sync) -> Result<(), E> {
    let mut pieces = pieces.into_iter();
    let Some(first) = pieces.next() else {
        return Ok(());
    };
    if pieces.len() == 0 {
        return work(first); // one piece: no thread, no scope
    }
    let work = &work;
    std::thread::scope(|s| {
        let others: Vec<_> = pieces.map(|p| s.spawn(move || work(p))).collect();
        let mut result = work(first);
        for h in others {
            let r = h.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            if result.is_ok() {
                result = r;
            }
        }
        result
    })
}
