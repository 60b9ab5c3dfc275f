//! Tests only: the iceoryx2 type names of the wire messages. iceoryx2 compares them
//! when a port opens a service, so they are what makes two builds (or an agent written
//! in another language) that disagree on a layout refuse to connect; a name changed by
//! accident would silently cut every other-language agent off.
//!
//! Not for: the layouts themselves (see the tests of `swarm_model::protocol`).

use iceoryx2::prelude::ZeroCopySend;
use swarm_model::protocol::{
    Broadcast, Command, Fix, RadioMsg, SenseHeader, TelemetryAgent, TelemetryHeader,
};

/// The name iceoryx2 sees for `T`.
fn name<T: ZeroCopySend>() -> &'static str {
    // SAFETY: `type_name` only returns the string given to the derive; the caller's
    // obligation (one name, one layout) is what this test and the layout tests pin.
    unsafe { <T as ZeroCopySend>::type_name() }
}

#[test]
fn every_wire_type_has_its_versioned_name() {
    assert_eq!(name::<RadioMsg>(), "swarm::RadioMsg::v1");
    assert_eq!(name::<SenseHeader>(), "swarm::SenseHeader::v1");
    assert_eq!(name::<Command>(), "swarm::Command::v2");
    assert_eq!(name::<Fix>(), "swarm::Fix::v2");
    assert_eq!(name::<Broadcast>(), "swarm::Broadcast::v1");
    assert_eq!(name::<TelemetryAgent>(), "swarm::TelemetryAgent::v1");
    assert_eq!(name::<TelemetryHeader>(), "swarm::TelemetryHeader::v1");
}
