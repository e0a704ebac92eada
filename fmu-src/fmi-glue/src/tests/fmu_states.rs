//! FMU states: ownership, rollback, serialization and what a forged or foreign state gets (FMI 2.0 section 2.1.8).

use super::*;

#[test]
fn snapshot_rollback_continues_bit_identically() {
    let mut i = initialized(Interface::CoSimulation);
    i.do_step(0.0, 0.5).unwrap();
    let saved = i.get_fmu_state(None).unwrap();
    i.do_step(0.5, 0.25).unwrap();
    let first = real(&mut i, "x");
    i.set_fmu_state(saved).unwrap();
    i.do_step(0.5, 0.25).unwrap();
    assert_eq!(real(&mut i, "x").to_bits(), first.to_bits());
    assert_eq!(i.real_status(LAST_SUCCESSFUL_TIME), Ok(0.75));
}

/// An instance owns its FMU states: a freed one, another instance's or a made-up value
/// is refused with the reason; overwriting keeps the handle; freeing the instance frees
/// every state it still holds (the Box drop, checked by valgrind on the built FMUs).
#[test]
fn fmu_states_belong_to_the_instance_that_made_them() {
    let mut a = initialized(Interface::CoSimulation);
    let mut b = initialized(Interface::CoSimulation);
    let h = a.get_fmu_state(None).unwrap();
    let refused = |r: Result<(), Fault>| match r {
        Err(Fault::Refused(m)) => m,
        other => panic!("accepted: {other:?}"),
    };
    assert!(refused(b.set_fmu_state(h)).contains("belongs to another instance"));
    a.do_step(0.0, 0.5).unwrap();
    assert_eq!(a.get_fmu_state(Some(h)), Ok(h), "a non-NULL state is overwritten");
    assert_eq!(a.saved_states(), 1);
    let foreign = Handle::from_address(0x5555_0000).unwrap();
    assert!(refused(a.set_fmu_state(foreign)).contains("foreign or corrupted pointer"));
    assert!(matches!(a.get_fmu_state(Some(foreign)), Err(Fault::Refused(_))));
    a.free_fmu_state(h).unwrap();
    assert!(refused(a.set_fmu_state(h)).contains("was freed"));
    assert!(refused(a.free_fmu_state(h)).contains("was freed"), "no double free");
    assert_eq!(a.saved_states(), 0);
    for _ in 0..5 {
        a.get_fmu_state(None).unwrap();
    }
    assert_eq!(a.saved_states(), 5);
    a.do_step(0.5, 0.5).unwrap();
    assert_eq!(b.state(), State::StepComplete, "refusals changed nothing");
}

#[test]
fn serialized_state_restores_into_a_fresh_instance_bit_identically() {
    for interface in [Interface::CoSimulation, Interface::ModelExchange] {
        let mut a = initialized(interface);
        a.set_real(&[vr("k")], &[1.5]).unwrap();
        let saved = a.get_fmu_state(None).unwrap();
        let bytes = serialized(&a, saved);
        let mut b = instance(interface);
        let restored = b.deserialize(&bytes, None).unwrap();
        b.set_fmu_state(restored).unwrap();
        assert_eq!(b.state(), a.state());
        assert_eq!(real(&mut b, "der(x)").to_bits(), real(&mut a, "der(x)").to_bits());
    }
}

#[test]
fn a_state_of_the_other_interface_is_refused() {
    let mut cs = initialized(Interface::CoSimulation);
    let mut me = initialized(Interface::ModelExchange);
    let saved = cs.get_fmu_state(None).unwrap();
    let restored = me.deserialize(&serialized(&cs, saved), None).unwrap();
    let r = me.set_fmu_state(restored);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("CoSimulation instance")));
    assert_eq!(me.state(), State::EventMode);
}

#[test]
fn truncated_corrupted_or_foreign_buffers_are_refused() {
    let mut i = initialized(Interface::CoSimulation);
    let h = i.get_fmu_state(None).unwrap();
    let bytes = serialized(&i, h);
    let mut refused = |b: &[u8]| match i.deserialize(b, None) {
        Err(Fault::Refused(m)) => m,
        _ => panic!("accepted a bad buffer"),
    };
    assert!(refused(&bytes[..bytes.len() - 1]).contains("truncated"));
    assert!(refused(&bytes[..10]).contains("header"));
    assert!(refused(&[]).contains("header"));
    let mut flipped = bytes.clone();
    flipped[40] ^= 0x10;
    assert!(refused(&flipped).contains("checksum"));
    let mut version = bytes.clone();
    version[8] = 9;
    assert!(refused(&version).contains("version 9"));
    // a state of a previous release (format 6, no digest of external data) says so
    version[8] = 6;
    let old = refused(&version);
    assert!(old.contains("serialization version 6, this FMU reads 7"), "{old}");
    assert!(old.contains("another release of this FMU"), "{old}");
    assert!(refused(b"PK\x03\x04 not a state at all, just some bytes").contains("header"));
    // every single-byte truncation and corruption is refused, never accepted or panicking
    for n in 0..bytes.len() {
        assert!(i.deserialize(&bytes[..n], None).is_err(), "prefix of {n} bytes accepted");
        let mut c = bytes.clone();
        c[n] = c[n].wrapping_add(1);
        assert!(i.deserialize(&c, None).is_err(), "byte {n} changed and accepted");
    }
    let mut longer = bytes.clone();
    longer.extend_from_slice(&[0; 16]);
    assert!(i.deserialize(&longer, None).is_ok(), "bytes past the state's length are ignored");
    assert_eq!(i.saved_states(), 2, "the refused buffers made no state");
}

/// An importer that never frees its FMU states gets fmi2Error past MAX_LIVE of them, not
/// an abort when memory runs out; freeing one makes room again.
#[test]
fn past_max_live_fmu_states_get_fmu_state_is_refused() {
    let mut i = initialized(Interface::CoSimulation);
    let mut last = None;
    for _ in 0..crate::state_store::MAX_LIVE {
        last = Some(i.get_fmu_state(None).unwrap());
    }
    let r = i.get_fmu_state(None);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("free some")));
    i.free_fmu_state(last.unwrap()).unwrap();
    assert!(i.get_fmu_state(None).is_ok());
}

/// A forged state with a valid checksum obeys the rules of fmi2SetReal and of
/// initialization, checked when it is deserialized (not at the next read).
#[test]
fn forged_states_with_a_valid_checksum_are_refused_at_deserialize() {
    let mut i = initialized(Interface::CoSimulation);
    i.do_step(0.0, 0.5).unwrap();
    let h = i.get_fmu_state(None).unwrap();
    let bytes = serialized(&i, h);
    // layout of serialize.rs: header, GUID, interface, standard, state, flags, time,
    // start, stop, tolerance, values
    let flags = 8 + 4 + 8 + 4 + crate::token::token::<Dahlquist>().len() + 3;
    let stop = flags + 1 + 8 + 8;
    let tolerance = stop + 8;
    let first_value = tolerance + 8 + 4;
    let forge = |at: usize, patch: &[u8]| {
        let mut b = bytes.clone();
        b[at..at + patch.len()].copy_from_slice(patch);
        crate::serialize::reseal(&mut b);
        b
    };
    let mut refused = |b: Vec<u8>| match i.deserialize(&b, None) {
        Err(Fault::Refused(m)) => m,
        other => panic!("a forged state was accepted: {other:?}"),
    };
    let k = first_value; // k is the first settable variable
    assert!(refused(forge(k, &(-1.0f64).to_le_bytes())).contains("k = -1 must be"));
    assert!(refused(forge(k, &f64::NAN.to_le_bytes())).contains("k = NaN"));
    let stop_defined = forge(flags, &[bytes[flags] | 1]);
    let mut early = stop_defined.clone();
    early[stop..stop + 8].copy_from_slice(&(-1.0f64).to_le_bytes());
    crate::serialize::reseal(&mut early);
    assert!(refused(early).contains("stop time -1.0 before the start 0.0"));
    let cleared = bytes[flags] & !8;
    assert!(refused(forge(flags, &[cleared])).contains("initialized = false"));
    let mut b = forge(flags, &[bytes[flags] | 16]);
    b[tolerance..tolerance + 8].copy_from_slice(&(-1.0f64).to_le_bytes());
    crate::serialize::reseal(&mut b);
    assert!(refused(b).contains("tolerance = -1.0 in the state"));
    let held = first_value + 8 * 3; // after k, x0 and x_end: one byte
    let two = refused(forge(held, &[2]));
    assert!(two.contains("held = 2 is neither false (0) nor true (1)"), "{two}");
    // then label: its length (u32) and UTF-8 bytes, "decay"
    let label = held + 1 + 4;
    assert_eq!(&bytes[label..label + 5], b"decay");
    let not_utf8 = refused(forge(label, &[0xff]));
    assert!(not_utf8.contains("label is not UTF-8 in the state"), "{not_utf8}");
    let nul = refused(forge(label + 2, &[0]));
    assert!(nul.contains("label holds a NUL character in the state"), "{nul}");
    assert_eq!(i.saved_states(), 1, "no forged state was kept");
    assert!(i.deserialize(&forge(k, &2.0f64.to_le_bytes()), None).is_ok(), "a valid k");
}

/// A state taken through one standard is refused by an instance of the other, however
/// it travels (FMU state or serialized bytes).
#[test]
fn a_state_of_the_other_standard_is_refused() {
    let mut two = initialized(Interface::CoSimulation);
    let mut three = initialized3(Interface::CoSimulation, (false, false));
    let saved = two.get_fmu_state(None).unwrap();
    let r = three.deserialize(&serialized(&two, saved), None);
    assert!(matches!(r, Err(Fault::Refused(m)) if m.contains("through Fmi2")));
    let saved = three.get_fmu_state(None).unwrap();
    let bytes = serialized(&three, saved);
    let mut fresh = instance3(Interface::CoSimulation, (false, false));
    let h = fresh.deserialize(&bytes, None).unwrap();
    fresh.set_fmu_state(h).unwrap();
    assert_eq!(fresh.state(), State::StepComplete);
}
