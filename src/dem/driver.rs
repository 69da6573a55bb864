//! The schedule of a DEM run: settle with the plate at rest, drive, trace the plate and
//! the centre of mass, strobe the camera every two drive periods at a chosen phase,
//! switch the plate friction, checkpoint. [`Driver::advance`] steps the system to the
//! next event and returns it; the caller does the I/O, so the run itself does none.

use super::engine::Engine;
use super::DemError;
use serde::{Deserialize, Serialize};

/// What happened.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// A trace sample was appended to [`Driver::trace`].
    Trace,
    /// The camera fires: strobe number `k` (frame index), at drive time t.
    Strobe(usize),
    /// The plate friction switched to this value.
    Switch(f64),
    /// Time for a checkpoint.
    Checkpoint,
    /// Another 1000 settling steps taken.
    Settling,
    /// Settling finished; the drive starts.
    DriveStarts,
    /// The run is complete.
    Done,
}

/// One trace row.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TraceRow {
    /// Drive time (√(d/g)).
    pub time: f64,
    /// Plate height (d).
    pub plate_z: f64,
    /// Centre-of-mass height (d).
    pub com_z: f64,
    /// Kinetic energy per grain (m g d).
    pub kinetic_per_grain: f64,
    /// The plate's instantaneous angular frequency dφ/dt (1/√(d/g)) of a frequency-
    /// modulated drive (None without modulation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive_omega: Option<f64>,
    /// The layer's agitation (None in traces recorded before it was kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agitation: Option<super::Agitation>,
}

/// A scheduled switch of the plate friction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrictionSwitch {
    /// Drive time of the switch (√(d/g)).
    pub time: f64,
    /// The plate friction after it.
    pub friction_after: f64,
    /// Whether it has happened.
    pub done: bool,
}

/// A run's timetable as plain numbers, all a [`Driver`] needs (a scene file builds it:
/// `DemScene::timetable`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timetable {
    /// The drive's period T (√(d/g)).
    pub period: f64,
    /// Settling steps before the drive starts.
    pub settle_steps: u64,
    /// Driven periods.
    pub periods: f64,
    /// Trace samples per period.
    pub trace_per_period: usize,
    /// The first strobe's time over T: its period plus the strobe phase as a fraction of
    /// a period.
    pub first_strobe: f64,
    /// Drive periods between checkpoints.
    pub checkpoint_periods: f64,
    /// The plate-friction switch, if any: (its drive period, the friction after).
    pub switch: Option<(f64, f64)>,
}

/// The run's schedule state (serialized into checkpoints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Driver {
    /// Settling steps still to take.
    pub settle_left: u64,
    /// Drive periods T (√(d/g)).
    pub period: f64,
    /// Drive time at the end.
    pub end: f64,
    /// Next trace sample index.
    pub next_trace: u64,
    /// Trace interval.
    pub trace_dt: f64,
    /// Next strobe index.
    pub next_strobe: usize,
    /// Time of strobe 0.
    pub strobe0: f64,
    /// Next checkpoint index.
    pub next_checkpoint: u64,
    /// Checkpoint interval.
    pub checkpoint_dt: f64,
    /// The friction switch, if the scene has one.
    pub switch: Option<FrictionSwitch>,
    /// Trace rows so far.
    pub trace: Vec<TraceRow>,
    /// Wall seconds spent before the last resume.
    pub wall_before: f64,
    /// Drive time of this run's period 0 (√(d/g)): 0 for a run from a poured bed; for a
    /// run that continues another run's state, the first whole period at or after the
    /// state's time. Every time of the schedule counts from it.
    #[serde(default)]
    pub origin: f64,
    /// The bed's step count when this run began (a continued state's steps), so that
    /// the summary counts this run's steps only.
    #[serde(default)]
    pub steps_before: u64,
    /// Drive periods added to the scene's by `granlat dem --extend` (0 for a run as the
    /// scene gives it).
    #[serde(default)]
    pub extended_periods: f64,
}

impl Driver {
    /// The schedule of timetable `t`.
    pub fn new(t: &Timetable) -> Driver {
        let period = t.period;
        Driver {
            settle_left: t.settle_steps,
            period,
            end: t.periods * period,
            next_trace: 0,
            trace_dt: period / t.trace_per_period as f64,
            next_strobe: 0,
            strobe0: t.first_strobe * period,
            next_checkpoint: 1,
            checkpoint_dt: t.checkpoint_periods * period,
            switch: t.switch.map(|(at, after)| FrictionSwitch {
                time: at * period,
                friction_after: after,
                done: false,
            }),
            trace: Vec::new(),
            wall_before: 0.0,
            origin: 0.0,
            steps_before: 0,
            extended_periods: 0.0,
        }
    }

    /// The same schedule `periods` drive periods longer: a finished run's record extended
    /// (its trace, strobes and checkpoints go on as an uninterrupted run of that length
    /// would take them).
    pub fn extend(&mut self, periods: f64) {
        self.end += periods * self.period;
        self.extended_periods += periods;
    }

    /// The schedule of timetable `t` continuing a state at drive time `time` (another
    /// run's end or checkpoint) of a bed stepping by `dt`: no settling, and every time of
    /// the schedule counted from the first whole drive period at or after `time` (within
    /// half a step), so the strobe phase and the plate's phase stay the timetable's.
    pub fn continued(t: &Timetable, dt: f64, time: f64) -> Driver {
        let mut d = Driver::new(t);
        // Whole periods: a state saved at the end of a period starts there, not one
        // period later — a run ends within half a step of its end time, either side.
        d.origin = d.period * ((time - 0.5 * dt) / d.period - 1e-9).ceil();
        d.settle_left = 0;
        // A state saved at its run's end carries that instant's trace sample in the
        // source's trace.csv, and its velocities (a snapshot's, half a kick on) do not
        // give that instant's kinetic energy: the trace starts one sample later.
        if (time - d.origin).abs() <= 0.5 * dt {
            d.next_trace = 1;
        }
        d.end += d.origin;
        d.strobe0 += d.origin;
        if let Some(sw) = &mut d.switch {
            sw.time += d.origin;
        }
        d
    }

    /// Drive time of strobe k: t₀ + 2kT (the unmodulated plate's).
    pub fn strobe_time(&self, k: usize) -> f64 {
        self.strobe0 + 2.0 * k as f64 * self.period
    }

    /// When the camera fires strobe k: the time at which the plate's phase φ(t) reaches
    /// ω (t₀ + 2kT) — the camera locked to the plate, every second cycle at the strobe
    /// phase, as an experiment strobes from its drive signal. Without modulation that is
    /// [`Driver::strobe_time`]; a modulated plate runs ahead (φ ≥ ωt), so its strobes come
    /// earlier, by up to 2Ω_s/(Ω_r ω). (A clock-timed camera would see the period-doubled
    /// pattern at drifting phases of its cycle — its peaks and cells swapping as the
    /// plate's phase slips by a cycle.) Newton's iteration on φ(t) − ω t_k, monotone
    /// with φ̇ ≥ ω − Ω_s > 0, to 1e-13 of the phase.
    pub fn strobe_at(&self, k: usize, params: &super::Params) -> f64 {
        let nominal = self.strobe_time(k);
        if params.modulation.is_none() {
            return nominal;
        }
        let target = params.omega * nominal;
        let mut t = nominal;
        for _ in 0..60 {
            let (phi, dphi, _) = params.plate_phase(t);
            let miss = phi - target;
            if miss.abs() <= 1e-13 * target.abs().max(1.0) {
                break;
            }
            t -= miss / dphi;
        }
        t
    }

    /// Number of strobes the whole run takes.
    pub fn strobe_count(&self) -> usize {
        if self.strobe0 > self.end {
            0
        } else {
            ((self.end - self.strobe0) / (2.0 * self.period)).floor() as usize + 1
        }
    }

    /// Steps from a state at drive time `time` (−T/4 when the drive has yet to start)
    /// to the end, plus `settle_steps`, for step `dt`.
    pub fn total_steps(&self, dt: f64, settle_steps: u64, time: f64) -> u64 {
        settle_steps + ((self.end - time) / dt).ceil().max(0.0) as u64
    }

    /// Steps still to take from a state at drive time `time`: the settling left, then
    /// the drive from −T/4 (where a settled bed starts) or from `time` to the end.
    pub fn steps_left(&self, dt: f64, time: f64) -> u64 {
        let from = if self.settle_left > 0 {
            -0.25 * self.period
        } else {
            time
        };
        self.total_steps(dt, self.settle_left, from)
    }

    /// Step until the next event. The stepping runs on a worker of rayon's pool, so its
    /// parallel sweeps do not pay a cross-thread hand-off each.
    pub fn advance<E: Engine>(&mut self, sys: &mut E) -> Result<Event, DemError> {
        rayon::scope(|_| self.advance_here(sys))
    }

    fn advance_here<E: Engine>(&mut self, sys: &mut E) -> Result<Event, DemError> {
        if self.settle_left > 0 {
            if sys.driven() {
                sys.stop_drive();
            }
            let k = self.settle_left.min(1000);
            let mut taken = 0;
            sys.run(&mut |_| {
                taken += 1;
                taken < k
            })?;
            self.settle_left -= k;
            if self.settle_left > 0 {
                return Ok(Event::Settling);
            }
            sys.start_drive();
            return Ok(Event::DriveStarts);
        }
        let half = 0.5 * sys.params().dt;
        loop {
            let t = sys.time();
            if let Some(sw) = &mut self.switch {
                if !sw.done && t + half >= sw.time {
                    sys.set_plate_friction(sw.friction_after);
                    sw.done = true;
                    return Ok(Event::Switch(sw.friction_after));
                }
            }
            if t + half >= self.origin + self.next_trace as f64 * self.trace_dt {
                let tot = sys.totals();
                self.trace.push(TraceRow {
                    time: t,
                    plate_z: sys.plate_z(),
                    com_z: tot.com_z,
                    kinetic_per_grain: tot.kinetic / sys.grains().max(1) as f64,
                    drive_omega: sys
                        .params()
                        .modulation
                        .map(|_| sys.params().plate_phase(t).1),
                    agitation: Some(sys.agitation()),
                });
                self.next_trace += 1;
                return Ok(Event::Trace);
            }
            if self.next_strobe < self.strobe_count()
                && t + half >= self.strobe_at(self.next_strobe, sys.params())
            {
                self.next_strobe += 1;
                return Ok(Event::Strobe(self.next_strobe - 1));
            }
            if t + half >= self.origin + self.next_checkpoint as f64 * self.checkpoint_dt
                && t + half < self.end
            {
                self.next_checkpoint += 1;
                return Ok(Event::Checkpoint);
            }
            if t + half >= self.end {
                return Ok(Event::Done);
            }
            // No event is due: step until the earliest one is.
            let next = self.next_event(sys.params());
            sys.run(&mut |t| t + half < next)?;
        }
    }

    /// The drive time of the earliest pending event (the end at the latest).
    fn next_event(&self, params: &super::Params) -> f64 {
        let mut next = self
            .end
            .min(self.origin + self.next_trace as f64 * self.trace_dt)
            .min(self.origin + self.next_checkpoint as f64 * self.checkpoint_dt);
        if let Some(sw) = self.switch.filter(|sw| !sw.done) {
            next = next.min(sw.time);
        }
        if self.next_strobe < self.strobe_count() {
            next = next.min(self.strobe_at(self.next_strobe, params));
        }
        next
    }
}
