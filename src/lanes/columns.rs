//! Between sample-major records (what a sink and the GPU see) and the columns the lane paths
//! write and the statistics read.

/// Sample-major records from columns: `cols[w * n + j]` is word `w` of record `j`.
pub fn columns_to_records(cols: &[u32], words: usize, recs: &mut [u32]) {
    let n = recs.len() / words;
    for (j, rec) in recs.chunks_exact_mut(words).enumerate() {
        for (w, o) in rec.iter_mut().enumerate() {
            *o = cols[w * n + j];
        }
    }
}

/// Columns from sample-major records, the inverse of [`columns_to_records`].
pub fn records_to_columns(recs: &[u32], words: usize, cols: &mut [u32]) {
    let n = recs.len() / words;
    for (j, rec) in recs.chunks_exact(words).enumerate() {
        for (w, &v) in rec.iter().enumerate() {
            cols[w * n + j] = v;
        }
    }
}
