//! BVH motion capture: the hierarchy, any rotation channel order per joint,
//! and the global orientation of one joint composed along its chain.
//!
//! BVH is Y-up with the performer facing +Z in its rest pose, the same axes
//! as ours (docs/DESIGN.md, Conventions), so a global rotation read here is
//! already in the project's frame. Each joint's rotation is the product of
//! its rotation channels in the order listed
//! (`Zrotation Xrotation Yrotation` means Rz·Rx·Ry).

use super::{read_text, FormatError, Motion, Torso};
use glam::{Quat, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Channel {
    Position,
    Rotation(Vec3),
}

#[derive(Debug)]
struct Joint {
    name: String,
    parent: Option<usize>,
    /// (channel, index into the frame's values).
    channels: Vec<(Channel, usize)>,
}

/// Rotation of `joint` (local) in frame `values`.
fn local_rotation(joint: &Joint, values: &[f32]) -> Quat {
    let mut q = Quat::IDENTITY;
    for (c, i) in &joint.channels {
        if let Channel::Rotation(axis) = c {
            q *= Quat::from_axis_angle(*axis, values[*i].to_radians());
        }
    }
    q
}

/// The whitespace-separated words of a BVH file.
type Tokens<'a> = std::str::SplitWhitespace<'a>;

/// The next word, or an error saying the file ended where `what` was due.
fn expect(tokens: &mut Tokens, name: &str, what: &str) -> Result<String, FormatError> {
    tokens
        .next()
        .map(str::to_string)
        .ok_or_else(|| FormatError::new(name, format!("unexpected end of file, expected {what}")))
}

/// Reads `text` and returns the rotation of the joint named `head`
/// (case-insensitive) per frame, global or relative to a torso joint as
/// `torso` says, plus the jaw opening in degrees (rotation about X of a
/// child joint named `jaw`, if there is one).
pub fn read_bvh(
    reader: impl std::io::Read,
    name: &str,
    head: &str,
    torso: &Torso,
) -> Result<Motion, FormatError> {
    let text = read_text(reader, name)?;
    let text = text.as_str();
    let err = |message: String| FormatError::new(name, message);
    let mut tokens = text.split_whitespace();
    let (joints, channel_count) = read_hierarchy(&mut tokens, name)?;
    let head_idx = joints
        .iter()
        .position(|j| j.name.eq_ignore_ascii_case(head))
        .ok_or_else(|| {
            let names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
            err(format!(
                "no joint named `{head}` (joints: {}); name the head joint to use",
                names.join(", ")
            ))
        })?;
    let jaw_idx = joints
        .iter()
        .position(|j| j.parent == Some(head_idx) && j.name.eq_ignore_ascii_case("jaw"));
    let (frames, dt) = read_motion_header(&mut tokens, name)?;
    let chain = head_chain(&joints, head_idx, torso, name)?;
    // Sized from the text there is, not from the header's claim: every
    // value takes at least two bytes, so a file saying `Frames: 4000000000`
    // over two lines reserves nothing large.
    let room = frames.min(text.len() / (2 * channel_count.max(1)) + 1);
    let mut times = Vec::with_capacity(room);
    let mut rotations = Vec::with_capacity(room);
    let mut jaw = Vec::new();
    let mut values = vec![0f32; channel_count];
    for f in 0..frames {
        read_frame(&mut tokens, name, f, &mut values)?;
        let q = chain.iter().fold(Quat::IDENTITY, |q, &i| {
            q * local_rotation(&joints[i], &values)
        });
        times.push(f as f64 * dt);
        rotations.push(q.normalize());
        if let Some(ji) = jaw_idx {
            jaw.push(crate::motion::Pose::from_quat(local_rotation(&joints[ji], &values)).pitch);
        }
    }
    if tokens.next().is_some() {
        return Err(err(format!(
            "MOTION: more values than {frames} frames of {channel_count} channels"
        )));
    }
    Ok(Motion {
        times,
        rotations,
        jaw: (!jaw.is_empty()).then_some(jaw),
    })
}

/// The HIERARCHY section, up to and including the word `MOTION`: the
/// joints in file order and the number of channels per frame.
fn read_hierarchy(tokens: &mut Tokens, name: &str) -> Result<(Vec<Joint>, usize), FormatError> {
    let err = |message: String| FormatError::new(name, message);
    let mut joints: Vec<Joint> = Vec::new();
    let mut stack: Vec<Option<usize>> = Vec::new();
    let mut channel_count = 0usize;
    let mut pending_end_site = false;
    if expect(tokens, name, "HIERARCHY")? != "HIERARCHY" {
        return Err(err("not a BVH file (no HIERARCHY at the start)".into()));
    }
    loop {
        let word = expect(tokens, name, "MOTION")?;
        match word.as_str() {
            "ROOT" | "JOINT" => {
                let jname = expect(tokens, name, "a joint name")?;
                let parent = stack.last().copied().flatten();
                if word == "JOINT" && parent.is_none() {
                    return Err(err(format!("joint {jname} outside any ROOT")));
                }
                joints.push(Joint {
                    name: jname,
                    parent,
                    channels: Vec::new(),
                });
                pending_end_site = false;
            }
            "End" => {
                expect(tokens, name, "Site")?;
                pending_end_site = true;
            }
            "{" => {
                if pending_end_site {
                    stack.push(None);
                    pending_end_site = false;
                } else {
                    let idx = joints
                        .len()
                        .checked_sub(1)
                        .ok_or_else(|| err("`{` before any joint".into()))?;
                    stack.push(Some(idx));
                }
            }
            "}" => {
                stack
                    .pop()
                    .ok_or_else(|| err("unbalanced `}` in HIERARCHY".into()))?;
            }
            "OFFSET" => {
                for _ in 0..3 {
                    expect(tokens, name, "an OFFSET value")?;
                }
            }
            "CHANNELS" => {
                let joint = stack
                    .last()
                    .copied()
                    .flatten()
                    .ok_or_else(|| err("CHANNELS outside a joint".into()))?;
                read_channels(tokens, name, &mut joints[joint], &mut channel_count)?;
            }
            "MOTION" => break,
            other => return Err(err(format!("unexpected `{other}` in HIERARCHY"))),
        }
    }
    if !stack.is_empty() {
        return Err(err("unbalanced `{` in HIERARCHY".into()));
    }
    Ok((joints, channel_count))
}

/// A joint's CHANNELS line after the word: the count and the names, each
/// given the next index into the frame's values (`channel_count`).
fn read_channels(
    tokens: &mut Tokens,
    name: &str,
    joint: &mut Joint,
    channel_count: &mut usize,
) -> Result<(), FormatError> {
    let err = |message: String| FormatError::new(name, message);
    let n: usize = expect(tokens, name, "a channel count")?
        .parse()
        .map_err(|_| err("CHANNELS count is not a number".into()))?;
    if n > 12 {
        return Err(err(format!("CHANNELS {n}: at most 12 per joint")));
    }
    for _ in 0..n {
        let c = expect(tokens, name, "a channel name")?;
        let channel = match c.to_ascii_lowercase().as_str() {
            "xposition" | "yposition" | "zposition" => Channel::Position,
            "xrotation" => Channel::Rotation(Vec3::X),
            "yrotation" => Channel::Rotation(Vec3::Y),
            "zrotation" => Channel::Rotation(Vec3::Z),
            _ => {
                return Err(err(format!(
                    "unknown channel `{c}` in joint {} (expected X/Y/Z position or rotation)",
                    joint.name
                )))
            }
        };
        joint.channels.push((channel, *channel_count));
        *channel_count += 1;
    }
    Ok(())
}

/// The MOTION section's header: the frame count (at least 1) and the frame
/// time in seconds (positive).
fn read_motion_header(tokens: &mut Tokens, name: &str) -> Result<(usize, f64), FormatError> {
    let err = |message: String| FormatError::new(name, message);
    let mut header = |label: &str| -> Result<String, FormatError> {
        for part in label.split(' ') {
            let t = tokens
                .next()
                .ok_or_else(|| err(format!("MOTION: expected `{label}`")))?;
            if !t.eq_ignore_ascii_case(part) {
                return Err(err(format!("MOTION: expected `{label}`, found `{t}`")));
            }
        }
        tokens
            .next()
            .map(str::to_string)
            .ok_or_else(|| err(format!("MOTION: no value after `{label}`")))
    };
    let frames: usize = header("Frames:")?
        .parse()
        .map_err(|_| err("MOTION: `Frames:` is not a whole number".into()))?;
    let dt: f64 = header("Frame Time:")?
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite() && *v > 0.0)
        .ok_or_else(|| err("MOTION: `Frame Time:` must be a positive number".into()))?;
    if frames == 0 {
        return Err(err("MOTION: 0 frames".into()));
    }
    Ok((frames, dt))
}

/// The joints whose rotations compose the head's orientation, from the
/// top down: from the torso joint (exclusive) to the head.
fn head_chain(
    joints: &[Joint],
    head_idx: usize,
    torso: &Torso,
    name: &str,
) -> Result<Vec<usize>, FormatError> {
    let mut ancestors = Vec::new();
    let mut j = Some(head_idx);
    while let Some(i) = j {
        ancestors.push(i);
        j = joints[i].parent;
    }
    let torso_at = match torso {
        Torso::Global => None,
        Torso::Auto => ancestors
            .iter()
            .skip(1)
            .position(|&i| !joints[i].name.to_ascii_lowercase().contains("neck"))
            .map(|p| p + 1),
        Torso::Joint(t) => Some(
            ancestors
                .iter()
                .position(|&i| joints[i].name.eq_ignore_ascii_case(t))
                .filter(|&p| p > 0)
                .ok_or_else(|| {
                    FormatError::new(
                        name,
                        format!(
                            "no joint named `{t}` above `{}` to take the head relative to",
                            joints[head_idx].name
                        ),
                    )
                })?,
        ),
    };
    let mut chain: Vec<usize> = ancestors[..torso_at.unwrap_or(ancestors.len())].to_vec();
    chain.reverse();
    Ok(chain)
}

/// Frame `f`'s values, one per channel, into `values`.
fn read_frame(
    tokens: &mut Tokens,
    name: &str,
    f: usize,
    values: &mut [f32],
) -> Result<(), FormatError> {
    let err = |message: String| FormatError::new(name, message);
    let channel_count = values.len();
    for (c, v) in values.iter_mut().enumerate() {
        let t = tokens.next().ok_or_else(|| {
            err(format!(
                "MOTION: frame {f} has {c} of {channel_count} values (file ends early)"
            ))
        })?;
        *v = t
            .parse::<f32>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| err(format!("MOTION: frame {f}: `{t}` is not a finite number")))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::Pose;

    fn two_joint_bvh(order: &str, frames: &[[f32; 6]]) -> String {
        let mut s = format!(
            "HIERARCHY\nROOT Hips\n{{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition {order}\n \
             JOINT Head\n {{\n  OFFSET 0 10 0\n  CHANNELS 3 {order}\n  End Site\n  {{\n   OFFSET 0 1 0\n  }}\n }}\n}}\n\
             MOTION\nFrames: {}\nFrame Time: 0.1\n",
            frames.len()
        );
        for f in frames {
            s += &format!(
                "0 0 0 {} {} {} {} {} {}\n",
                f[0], f[1], f[2], f[3], f[4], f[5]
            );
        }
        s
    }

    #[test]
    fn channel_order_is_read_per_joint_and_composed_along_the_chain() {
        // Root rotates 20° about Y (listed last); head 10° about X (listed second).
        for order in [
            "Zrotation Xrotation Yrotation",
            "Xrotation Yrotation Zrotation",
        ] {
            let names: Vec<&str> = order.split(' ').collect();
            let value = |axis: &str, deg: f32| -> [f32; 3] {
                let mut v = [0.0; 3];
                v[names.iter().position(|n| n.starts_with(axis)).unwrap()] = deg;
                v
            };
            let (r, h) = (value("Y", 20.0), value("X", 10.0));
            let bvh = two_joint_bvh(order, &[[r[0], r[1], r[2], h[0], h[1], h[2]]]);
            let m = read_bvh(bvh.as_bytes(), "t.bvh", "head", &Torso::Global).unwrap();
            let want = Quat::from_rotation_y(20f32.to_radians())
                * Quat::from_rotation_x(10f32.to_radians());
            assert!(m.rotations[0].angle_between(want) < 1e-3, "{order}");
            let p = Pose::from_quat(m.rotations[0]);
            assert!((p.yaw - 20.0).abs() < 1e-3 && (p.pitch - 10.0).abs() < 1e-3);
        }
    }

    #[test]
    fn the_head_can_be_taken_relative_to_the_torso() {
        // Root (the torso here) turns 20° about Y, the head nods 10° on it.
        let order = "Zrotation Xrotation Yrotation";
        let bvh = two_joint_bvh(order, &[[0.0, 0.0, 20.0, 0.0, 10.0, 0.0]]);
        let global = read_bvh(bvh.as_bytes(), "t.bvh", "head", &Torso::Global).unwrap();
        assert!((Pose::from_quat(global.rotations[0]).yaw - 20.0).abs() < 1e-3);
        for torso in [Torso::Auto, Torso::Joint("hips".into())] {
            let m = read_bvh(bvh.as_bytes(), "t.bvh", "head", &torso).unwrap();
            let p = Pose::from_quat(m.rotations[0]);
            assert!(
                p.yaw.abs() < 1e-3 && (p.pitch - 10.0).abs() < 1e-3,
                "{torso:?} {p:?}"
            );
        }
        let e = read_bvh(
            bvh.as_bytes(),
            "t.bvh",
            "head",
            &Torso::Joint("head".into()),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("no joint named `head` above `Head`"), "{e}");
    }

    #[test]
    fn rotation_channels_multiply_in_listed_order() {
        let bvh = two_joint_bvh(
            "Zrotation Xrotation Yrotation",
            &[[30.0, 40.0, 50.0, 0.0, 0.0, 0.0]],
        );
        let m = read_bvh(bvh.as_bytes(), "t.bvh", "Head", &Torso::Global).unwrap();
        let want = Quat::from_rotation_z(30f32.to_radians())
            * Quat::from_rotation_x(40f32.to_radians())
            * Quat::from_rotation_y(50f32.to_radians());
        assert!(m.rotations[0].angle_between(want) < 1e-3);
    }

    #[test]
    fn bad_bvh_files_say_what_is_wrong() {
        let good = two_joint_bvh("Zrotation Xrotation Yrotation", &[[0.0; 6], [1.0; 6]]);
        let e = read_bvh(good.as_bytes(), "t.bvh", "neck", &Torso::Global)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("no joint named `neck`") && e.contains("Hips, Head"),
            "{e}"
        );
        let e = read_bvh(
            good.replace("Xrotation", "Wrotation").as_bytes(),
            "t.bvh",
            "head",
            &Torso::Global,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unknown channel `Wrotation`"), "{e}");
        let e = read_bvh(
            good.replace("1 1 1 1 1 1", "1 1 1 1 1").as_bytes(),
            "t.bvh",
            "head",
            &Torso::Global,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("file ends early"), "{e}");
        let e = read_bvh(
            good.replace("1 1 1 1 1 1", "1 1 1 nan 1 1 1").as_bytes(),
            "t.bvh",
            "head",
            &Torso::Global,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("not a finite number"), "{e}");
        let e = read_bvh("hello".as_bytes(), "t.bvh", "head", &Torso::Global)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.bvh: not a BVH"), "{e}");
    }

    #[test]
    fn a_frame_count_the_file_does_not_hold_is_an_error_not_an_allocation() {
        let good = two_joint_bvh("Zrotation Xrotation Yrotation", &[[0.0; 6]; 2]);
        let lying = good.replace("Frames: 2", "Frames: 4000000000");
        assert_ne!(lying, good);
        let e = read_bvh(lying.as_bytes(), "t.bvh", "head", &Torso::Global)
            .unwrap_err()
            .to_string();
        assert!(e.contains("file ends early"), "{e}");
    }
}
