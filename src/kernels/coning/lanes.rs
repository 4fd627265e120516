//! The CPU runner of the coning kernel: `W` trajectories (the instruction set's `SET`,
//! [`crate::lanes::Isa::shape`]) advance in lockstep, one per SIMD lane, so that the
//! integrator's step (nearly all of the work) runs on the vector units.
//!
//! The step and the observation of a sample (ln|w| and the phase) are vectorized: [`lawson_step`],
//! [`rk4_step`] and [`observe`] over [`Lanes`] are, lane by lane, the scalar operations, so each lane has the
//! bits of a scalar run. The rest of a trajectory's work (initialization, the bookkeeping of a
//! sample, the stop, the restart of pass B) is the scalar code of [`super::advance`], run for
//! one lane at a time on its own [`Trajectory`] whenever that lane reaches a grid sample; the lane's
//! state is copied into it before and back after, since a restart resets it. A lane whose
//! trajectory is done takes the next one from the queue at once, so lanes stay busy while
//! trajectories of very different lengths finish; once the queue is empty, the last few are
//! finished one by one by the scalar twin ([`SCALAR_TAIL`]).
//!
//! `budget` plays the part it has for [`super::advance`]: after every `budget` steps of a
//! trajectory its record is stored to words and loaded back, as between two calls, so that runs
//! with any budget can be compared with the GPU's chunked dispatches.

use super::{
    Input, Linear, Trajectory, advance, flags, init, integrator, lawson_step, model, observe, rec,
    rk4_step, sample,
};
use crate::exact::{LaneMask, Lanes, Real};
use crate::lanes::{SimdTask, simd};

/// When the queue is empty and at most this many lanes still run, they are finished one at a
/// time by the scalar twin: a vector step costs the same for one busy lane as for all, so a long
/// last trajectory would otherwise hold the thread for many times its own work.
const SCALAR_TAIL: usize = 4;

/// One lane's trajectory: its sample index, input, scalar record and step counters.
#[derive(Clone, Copy)]
struct Lane {
    id: usize,
    inp: Input,
    s: Trajectory,
    /// Steps since the record was last loaded (the budget's call boundary).
    since: u32,
    /// More steps than this means a corrupt input: the lane gives up (record not done).
    bound: u64,
}

/// The vector state of the lane set: the model, the step sizes, Lawson's matrices and the
/// integrator state per lane.
struct Vectors<const W: usize> {
    groups: [Lanes<W>; 8],
    linear: Linear<Lanes<W>>,
    h2: Lanes<W>,
    h: Lanes<W>,
    h6: Lanes<W>,
    /// `ln xi0`.
    y0: Lanes<W>,
    y: [Lanes<W>; 7],
    c: [Lanes<W>; 7],
}

impl<const W: usize> Vectors<W> {
    #[inline(always)]
    fn put_state(&mut self, i: usize, s: &Trajectory) {
        for j in 0..7 {
            self.y[j].0[i] = s.y[j];
            self.c[j].0[i] = s.c[j];
        }
    }

    #[inline(always)]
    fn take_state(&self, i: usize, s: &mut Trajectory) {
        for j in 0..7 {
            s.y[j] = self.y[j].0[i];
            s.c[j] = self.c[j].0[i];
        }
    }

    #[inline(always)]
    fn put_input(&mut self, i: usize, inp: &Input) {
        for (g, v) in self.groups.iter_mut().zip(inp.groups.to_array()) {
            g.0[i] = v;
        }
        self.h2.0[i] = inp.h2;
        self.h.0[i] = inp.h;
        self.h6.0[i] = inp.h6;
        self.y0.0[i] = inp.y0;
        let (l, m) = (&mut self.linear, &inp.linear);
        for (to, from) in [
            (&mut l.lin, &m.lin),
            (&mut l.inc, &m.inc),
            (&mut l.half, &m.half),
        ] {
            for (tr, fr) in to.iter_mut().zip(from) {
                for (t, f) in tr.iter_mut().zip(fr) {
                    t.0[i] = *f;
                }
            }
        }
    }

    /// One step of every lane by its own integrator: one vector step when the lanes agree
    /// (a study has one integrator), both and a choice per lane when they do not.
    #[inline(always)]
    fn step(&mut self, md: &super::Model<Lanes<W>>, lanes: &[Option<Lane>; W]) {
        let is_lawson = |l: &Lane| l.inp.integrator == integrator::LAWSON;
        let lawson = lanes.iter().flatten().any(is_lawson);
        let rk4 = lanes.iter().flatten().any(|l| !is_lawson(l));
        let rk = |v: &Self| rk4_step(md, &v.y, &v.c, v.h2, v.h, v.h6);
        let la = |v: &Self| lawson_step(md, &v.linear, &v.y, &v.c, v.h2, v.h, v.h6);
        (self.y, self.c) = match (lawson, rk4) {
            (true, false) => la(self),
            (false, _) => rk(self),
            (true, true) => {
                let ((mut y, mut c), (ly, lc)) = (rk(self), la(self));
                for (i, lane) in lanes.iter().enumerate() {
                    if lane.as_ref().is_some_and(is_lawson) {
                        for j in 0..7 {
                            y[j].0[i] = ly[j].0[i];
                            c[j].0[i] = lc[j].0[i];
                        }
                    }
                }
                (y, c)
            }
        };
    }
}

/// Run `l` to its end by the scalar [`advance`]: the same steps as the lane loop below, with its
/// call boundaries every `budget` steps and its step bound, in the same order (boundary, then
/// bound), so the record has the same bits.
#[inline(always)]
fn finish_scalar(l: &mut Lane, budget: u32) {
    while l.s.flags & flags::DONE == 0 && u64::from(l.s.steps) <= l.bound {
        // Steps to the next call boundary, or to the first step past the bound.
        let to_bound = l.bound + 1 - u64::from(l.s.steps);
        let n = u64::from(budget - l.since).min(to_bound) as u32;
        let before = l.s.steps;
        advance(&l.inp, &mut l.s, n);
        l.since += l.s.steps - before;
        if l.since >= budget && l.s.flags & flags::DONE == 0 {
            l.s = Trajectory::load(&words(l));
            l.since = 0;
        }
    }
}

/// The record of `lane` as words.
#[inline(always)]
fn words(lane: &Lane) -> [u32; rec::WORDS] {
    let mut w = [0u32; rec::WORDS];
    lane.s.store(&mut w);
    w
}

/// Runs the trajectories that `next` hands out (sample indices into `inputs`, laid out as
/// [`super::input`]) to completion and passes each finished record to `done`, compiled for the
/// widest vector unit of the CPU.
pub fn run_queue(
    inputs: &[u32],
    next: &dyn Fn() -> Option<usize>,
    budget: u32,
    done: &mut dyn FnMut(usize, &[u32]),
) {
    simd(Queue {
        inputs,
        next,
        budget,
        done,
    });
}

/// [`run_queue`]'s arguments, as a task for [`simd`].
struct Queue<'a> {
    inputs: &'a [u32],
    next: &'a dyn Fn() -> Option<usize>,
    budget: u32,
    done: &'a mut dyn FnMut(usize, &[u32]),
}

impl SimdTask for Queue<'_> {
    type Output = ();
    #[inline(always)]
    fn run<const BLOCK: usize, const SET: usize>(self) {
        run_lanes::<SET>(self);
    }
}

#[inline(always)]
fn run_lanes<const W: usize>(
    Queue {
        inputs,
        next,
        budget,
        done,
    }: Queue,
) {
    let iw = super::input::WORDS;
    let budget = budget.max(1);
    let zero = Lanes::<W>::splat(0.0);
    let mut v = Vectors {
        groups: [zero; 8],
        linear: Linear {
            lin: [[zero; 7]; 7],
            inc: [[zero; 7]; 7],
            half: [[zero; 7]; 7],
        },
        h2: zero,
        h: zero,
        h6: zero,
        y0: zero,
        y: [zero; 7],
        c: [zero; 7],
    };
    let mut lanes: [Option<Lane>; W] = [None; W];
    let mut md = model(v.groups);
    let mut queue_empty = false;
    loop {
        // Refill: every lane without a running trajectory takes the next one. Idle lanes (the
        // queue is empty) step whatever state they hold; nothing reads it.
        let mut refilled = false;
        for (i, lane) in lanes.iter_mut().enumerate() {
            while !queue_empty && lane.is_none_or(|l| l.s.flags & flags::DONE != 0) {
                if let Some(l) = lane.take() {
                    done(l.id, &words(&l));
                }
                let Some(id) = next() else {
                    queue_empty = true;
                    break;
                };
                let inp = Input::load(&inputs[id * iw..(id + 1) * iw]);
                let mut s = Trajectory::load(&[0; rec::WORDS]);
                init(&inp, &mut s);
                v.put_input(i, &inp);
                v.put_state(i, &s);
                *lane = Some(Lane {
                    id,
                    inp,
                    s,
                    since: 0,
                    bound: super::ConingCase::max_steps_of(&inp),
                });
                refilled = true;
            }
            if let Some(l) = lane.take_if(|l| l.s.flags & flags::DONE != 0) {
                done(l.id, &words(&l));
            }
        }
        let running = lanes.iter().flatten().count();
        if running == 0 {
            return;
        }
        if queue_empty && running <= SCALAR_TAIL {
            for (i, lane) in lanes.iter_mut().enumerate() {
                if let Some(mut l) = lane.take() {
                    v.take_state(i, &mut l.s);
                    finish_scalar(&mut l, budget);
                    done(l.id, &words(&l));
                }
            }
            return;
        }
        if refilled {
            md = model(v.groups);
        }
        v.step(&md, &lanes);
        // Every lane's observation of its new state, when some lane reaches a grid sample.
        let sampling = lanes
            .iter()
            .flatten()
            .any(|l| l.s.sub + 1 >= l.inp.substeps);
        let (lw, raw, tiny) = if sampling {
            observe(v.y[3], v.y[4], v.y0)
        } else {
            (zero, zero, LaneMask([0; W]))
        };
        for (i, lane) in lanes.iter_mut().enumerate() {
            let Some(l) = lane else { continue };
            l.s.steps += 1;
            l.s.sub += 1;
            l.since += 1;
            if l.s.sub >= l.inp.substeps {
                l.s.sub = 0;
                l.s.k += 1;
                v.take_state(i, &mut l.s);
                sample(&l.inp, &mut l.s, (lw.0[i], raw.0[i], tiny.0[i] != 0));
                v.put_state(i, &l.s);
            }
            if l.since >= budget && (l.s.flags & flags::DONE) == 0 {
                // A call boundary: the record goes through its words (NaNs made canonical).
                v.take_state(i, &mut l.s);
                l.s = Trajectory::load(&words(l));
                v.put_state(i, &l.s);
                l.since = 0;
            }
            if u64::from(l.s.steps) > l.bound {
                v.take_state(i, &mut l.s);
                done(l.id, &words(l));
                *lane = None;
            }
        }
    }
}
