use super::*;
use crate::message::{FitnessMessage, ParameterMessage};

fn message(fitness: Option<FitnessMessage>) -> MasterBroadcast {
    MasterBroadcast {
        seq: 7,
        parameters: vec![ParameterMessage {
            module: 1,
            energy: 0.3,
            phase: 1.0,
        }],
        fitness,
    }
}

#[test]
fn a_broadcast_message_decodes_to_what_was_encoded() {
    for fitness in [
        None,
        Some(FitnessMessage {
            evaluation: 4,
            segment: 2,
            fitness: 0.05,
        }),
    ] {
        let m = message(fitness);
        let bytes = encode_parameters(&m).expect("encodes");
        assert_eq!(decode_parameters(&bytes), Some(m));
    }
}

#[test]
fn a_corrupt_broadcast_or_one_with_a_fitness_no_master_sends_is_refused() {
    let bytes = encode_parameters(&message(None)).expect("encodes");
    assert_eq!(decode_parameters(&bytes[..bytes.len() - 1]), None, "cut");
    assert_eq!(decode_parameters(&[0xff; 3]), None, "noise");
    let forged = [
        (0, 0, f64::NAN),
        (0, 0, f64::INFINITY),
        (0, 0, 1e6),
        (1, 3, 0.05),
    ];
    for (evaluation, segment, fitness) in forged {
        let m = message(Some(FitnessMessage {
            evaluation,
            segment,
            fitness,
        }));
        let bytes = encode_parameters(&m).expect("encodes");
        assert_eq!(decode_parameters(&bytes), None, "{m:?}");
    }
}
