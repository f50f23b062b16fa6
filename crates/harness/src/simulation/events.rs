//! What changed between steps: the events of one step, preallocated.

use std::sync::Arc;

use crate::controller::Output;
use crate::record::{ClassChange, Event, EventKind, PainClass, ThermalClass};
use crate::script::{clone_with_room, Fired};

/// Events between steps: what changed since the previous step. Preallocated, so that a step
/// allocates nothing (a warning's text excepted); a clone keeps that room.
#[derive(Debug)]
pub(super) struct EventTracker {
    pub(super) list: Vec<Event>,
    pain: PainClass,
    thermal: ThermalClass,
    in_contact: bool,
    fault: bool,
    contact_begins: Arc<str>,
    contact_lost: Arc<str>,
}

impl Clone for EventTracker {
    fn clone(&self) -> Self {
        EventTracker {
            list: clone_with_room(&self.list),
            contact_begins: Arc::clone(&self.contact_begins),
            contact_lost: Arc::clone(&self.contact_lost),
            ..*self
        }
    }
}

impl EventTracker {
    pub(super) fn new(script_events: usize) -> Self {
        EventTracker {
            // Every scripted label, contact, two transitions, a fault, a divergence.
            list: Vec::with_capacity(script_events + 5),
            pain: PainClass::I,
            thermal: ThermalClass::Normal,
            in_contact: false,
            fault: false,
            contact_begins: Arc::from("tissue contact begins"),
            contact_lost: Arc::from("contact lost"),
        }
    }

    pub(super) fn push(&mut self, step: u64, t_s: f64, kind: EventKind) {
        self.list.push(Event { step, t_s, kind });
    }

    /// The events of step `k` after the controller's `out`.
    pub(super) fn after_step(
        &mut self,
        k: u64,
        t: f64,
        fired: &mut Fired,
        in_contact: bool,
        out: &Output,
    ) {
        for label in fired.labels.drain(..) {
            self.push(k, t, EventKind::Note(label));
        }
        if in_contact != self.in_contact {
            let text = if in_contact {
                &self.contact_begins
            } else {
                &self.contact_lost
            };
            let note = EventKind::Note(Arc::clone(text));
            self.push(k, t, note);
            self.in_contact = in_contact;
        }
        if out.pain != self.pain {
            let from = std::mem::replace(&mut self.pain, out.pain);
            let change = ClassChange::Mechanical { from, to: out.pain };
            self.push(k, t, EventKind::Transition(change));
        }
        if out.thermal != self.thermal {
            let from = std::mem::replace(&mut self.thermal, out.thermal);
            let change = ClassChange::Thermal {
                from,
                to: out.thermal,
            };
            self.push(k, t, EventKind::Transition(change));
        }
        // An input fault puts the aRNS in its safe state (latched class IV, passive torque);
        // log the first step of each faulty stretch.
        if let (Some(fault), false) = (&out.fault, self.fault) {
            let text = format!("aRNS input fault, safe state: {fault}");
            self.push(k, t, EventKind::Warning(text));
        }
        self.fault = out.fault.is_some();
    }
}
