//! Whole records of the first [`RECORD_CAP`] valid samples of a run's range, inputs, outputs
//! and flags together, with their sample indexes: what the report's sensitivity, worst-case and
//! model-view sections read (samples.csv may be off). Kept block by block like the quantile
//! values, so a resumed or merged run keeps the same ones.

/// Valid samples whose records a run keeps.
pub const RECORD_CAP: usize = 1 << 16;

/// Records in columns: `words[w][i]` is word `w` of the record of sample `index[i]` (the global
/// index: `replicate * samples + index`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Records {
    pub index: Vec<u64>,
    pub words: Vec<Vec<u32>>,
}

impl Records {
    /// No records of `words` words.
    pub fn empty(words: usize) -> Self {
        Self {
            index: Vec::new(),
            words: vec![Vec::new(); words],
        }
    }

    pub fn len(&self) -> usize {
        self.index.len()
    }

    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    /// Append the first `n` records of `o` (all of them if it has fewer); how many went in.
    pub fn extend_from(&mut self, o: &Records, n: usize) -> usize {
        let n = n.min(o.len());
        self.index.extend_from_slice(&o.index[..n]);
        for (w, ow) in self.words.iter_mut().zip(&o.words) {
            w.extend_from_slice(&ow[..n]);
        }
        n
    }

    /// Records `from..from + n`.
    pub fn slice(&self, from: usize, n: usize) -> Records {
        Records {
            index: self.index[from..from + n].to_vec(),
            words: self
                .words
                .iter()
                .map(|w| w[from..from + n].to_vec())
                .collect(),
        }
    }

    /// Word `w` of every record as an f32 (a float column).
    pub fn floats(&self, w: usize) -> &[f32] {
        bytemuck::cast_slice(&self.words[w])
    }
}

#[cfg(test)]
mod tests {
    use super::Records;

    #[test]
    fn records_append_up_to_the_room_and_slice_back() {
        let one = Records {
            index: vec![4, 7, 9],
            words: vec![
                vec![1.5f32.to_bits(), 2.5f32.to_bits(), 3.5f32.to_bits()],
                vec![1, 2, 3],
            ],
        };
        let mut all = Records::empty(2);
        assert_eq!(all.extend_from(&one, 2), 2, "room for two");
        assert_eq!(all.extend_from(&one, 5), 3, "all three");
        assert_eq!(all.index, vec![4, 7, 4, 7, 9], "indexes in order");
        assert_eq!(all.floats(0)[2..], [1.5, 2.5, 3.5], "a float column");
        assert_eq!(all.slice(2, 3), one, "the second part back");
    }
}
