//! Out-of-range finger, digit and link indices are typed errors naming the
//! index and the valid range (they used to be clamped to the nearest valid
//! one, giving another finger's or digit's answer without a word).

use feelgrasp::hand::pamh::{self, FINGERS, MOVING_DIGITS};
use feelgrasp::hand::{HandError, Pamh};

fn out_of_range(kind: &'static str, index: usize, start: usize, end: usize) -> HandError {
    HandError::IndexOutOfRange {
        kind,
        index,
        start,
        end,
    }
}

#[test]
fn a_finger_past_the_thumb_and_two_fingers_is_refused() {
    let h = Pamh::builtin();
    assert_eq!(FINGERS, 0..3);
    for i in [3, 4, usize::MAX] {
        let want = out_of_range("finger", i, 0, 3);
        assert_eq!(h.try_a0(i, 0.2).unwrap_err(), want);
        assert_eq!(h.try_a1(i).unwrap_err(), want);
        assert_eq!(h.try_finger_frames(i, [0.0; 3]).unwrap_err(), want);
        assert_eq!(h.try_tip_normal(i, [0.0; 3]).unwrap_err(), want);
        assert_eq!(pamh::try_finger_joint_range(i).unwrap_err(), want);
    }
    let e = h.try_a1(3).unwrap_err().to_string();
    assert!(e.contains("finger index 3") && e.contains("0..3"), "{e}");
}

#[test]
fn valid_fingers_keep_their_own_frames_and_joints() {
    let h = Pamh::builtin();
    let ranges: Vec<_> = FINGERS
        .map(|i| pamh::try_finger_joint_range(i).unwrap())
        .collect();
    assert_eq!(ranges, vec![0..3, 3..5, 5..7]);
    // Fingers 1 and 2 sit on opposite sides of the palm: their A_{i,1}
    // differ, so a clamp of 3 to 2 would not have been harmless.
    let (a1, a2) = (h.try_a1(1).unwrap(), h.try_a1(2).unwrap());
    assert!((a1.translation.vector - a2.translation.vector).norm() > 0.01);
    for i in FINGERS {
        assert_eq!(h.try_a1(i).unwrap(), h.a1(i));
        assert_eq!(
            h.try_finger_frames(i, [0.1, 0.2, 0.3]).unwrap(),
            h.finger_frames(i, [0.1, 0.2, 0.3])
        );
    }
}

#[test]
fn only_digits_2_and_3_have_an_a_matrix_and_a_taxel_pad() {
    let h = Pamh::builtin();
    assert_eq!(MOVING_DIGITS, 2..4);
    for j in [0, 1, 4, 9] {
        let want = out_of_range("digit", j, 2, 4);
        assert_eq!(h.try_a_j(j, 0.3).unwrap_err(), want);
        assert_eq!(h.try_s_matrix(j, false).unwrap_err(), want);
        assert_eq!(h.try_s_matrix(j, true).unwrap_err(), want);
    }
    // Digit j's A matrix translates by its own length L_j along x at
    // theta = 0 (eqs. (11), (12)): 45 mm for digit 2, 35 mm for digit 3.
    for (j, len) in [(2, 0.045), (3, 0.035)] {
        let a = h.try_a_j(j, 0.0).unwrap();
        assert!((a.translation.vector.x - len).abs() < 1e-12, "{j}");
        assert_eq!(h.try_s_matrix(j, false).unwrap().len(), 9);
    }
}

#[test]
#[should_panic(expected = "finger index 3 is out of range")]
fn the_unchecked_frame_of_a_fourth_finger_panics_instead_of_giving_the_third() {
    Pamh::builtin().a1(3);
}

#[test]
#[should_panic(expected = "digit index 4 is out of range")]
fn the_unchecked_a_matrix_of_a_fourth_digit_panics_instead_of_giving_the_third() {
    Pamh::builtin().a_j(4, 0.0);
}

#[test]
fn a_link_past_the_last_has_no_chain() {
    let m = Pamh::builtin().model;
    let n = m.links.len();
    assert_eq!(
        m.try_chain_dofs(n).unwrap_err(),
        out_of_range("link", n, 0, n)
    );
    // The last link of finger 2 is moved by its two joints.
    let tip = m.fingers[2].tip_link;
    assert_eq!(m.try_chain_dofs(tip).unwrap(), vec![5, 6]);
    assert_eq!(m.chain_dofs(tip), vec![5, 6]);
}
