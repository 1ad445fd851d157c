//! Frame sequences: `--frames N --orbit DEGREES` renders `N` frames with the camera turned
//! about its look-at point around its up axis ([`shade::orbit`]), frame `k` by
//! `k * DEGREES / N` (so that a 360 degree orbit ends one step short of frame 0, and loops
//! without a repeated frame); `--frame K` renders frame `K` alone, the form a job array's task
//! wants. Output names carry the frame number through a printf-style pattern, `%d` or `%0Nd`
//! (`out_%04d.png` gives `out_0007.png` for frame 7).

use std::path::{Path, PathBuf};

/// A frame to render: its number in the sequence (`None` without `--frames`) and the angle
/// the camera is turned by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub index: Option<u32>,
    pub degrees: f64,
}

/// The frames one process renders: all `frames` of the orbit, or the one `only` names, or the
/// scene's own view when there is no sequence.
pub fn frames_to_render(frames: Option<u32>, orbit: f64, only: Option<u32>) -> Vec<Frame> {
    let Some(n) = frames else {
        return vec![Frame {
            index: None,
            degrees: 0.0,
        }];
    };
    let angle = |k: u32| f64::from(k) * orbit / f64::from(n);
    match only {
        Some(k) => vec![Frame {
            index: Some(k),
            degrees: angle(k),
        }],
        None => (0..n)
            .map(|k| Frame {
                index: Some(k),
                degrees: angle(k),
            })
            .collect(),
    }
}

/// An output path that may hold one frame-number pattern (`%d`, or `%0Nd` for `N` digits,
/// zero-padded).
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    path: PathBuf,
    /// The text before and after the pattern, and the width to pad to (0: none).
    parts: Option<(String, String, usize)>,
}

impl Pattern {
    /// Reads the pattern of `path`; an error for a `%` that is not one, and for two patterns.
    pub fn parse(path: &Path) -> Result<Pattern, String> {
        let Some(s) = path.to_str() else {
            return Ok(Pattern {
                path: path.to_path_buf(),
                parts: None,
            });
        };
        let mut found = None;
        let mut rest = s;
        let mut offset = 0;
        while let Some(at) = rest.find('%') {
            let after = &rest[at + 1..];
            let digits = after.chars().take_while(char::is_ascii_digit).count();
            let spec = &after[..digits];
            let valid = after[digits..].starts_with('d')
                && (spec.is_empty() || (spec.starts_with('0') && spec.len() >= 2));
            if !valid {
                return Err(format!(
                    "{s}: '%' starts no frame-number pattern (expected %d or %0Nd, e.g. \
                     out_%04d.png)"
                ));
            }
            if found.is_some() {
                return Err(format!("{s}: more than one frame-number pattern"));
            }
            let width: usize = if spec.is_empty() {
                0
            } else {
                spec[1..]
                    .parse()
                    .map_err(|_| format!("{s}: bad pattern width"))?
            };
            if width > 9 {
                return Err(format!("{s}: a frame number of more than 9 digits"));
            }
            let start = offset + at;
            let end = start + 1 + digits + 1;
            found = Some((s[..start].to_string(), s[end..].to_string(), width));
            offset = end;
            rest = &s[end..];
        }
        Ok(Pattern {
            path: path.to_path_buf(),
            parts: found,
        })
    }

    /// True when the path holds a frame-number pattern.
    pub fn has_pattern(&self) -> bool {
        self.parts.is_some()
    }

    /// The path of `frame`: the pattern replaced by its number; the path itself without a
    /// pattern or without a frame number.
    pub fn path(&self, frame: Option<u32>) -> PathBuf {
        match (&self.parts, frame) {
            (Some((before, after, width)), Some(k)) => {
                PathBuf::from(format!("{before}{k:0width$}{after}"))
            }
            _ => self.path.clone(),
        }
    }
}

/// Checks the output names against the frames: a sequence of more than one frame needs the
/// pattern in `-o` (every frame its own file, also for `--frame K`, which names frame `K`'s
/// file of the sequence), and in `--stats` when one process writes several; a pattern without
/// `--frames` is an error.
pub fn check_names(
    output: &Pattern,
    stats: Option<&Pattern>,
    frames: Option<u32>,
    rendered: usize,
) -> Result<(), String> {
    let pattern_needed = frames.is_some_and(|n| n > 1);
    if pattern_needed && !output.has_pattern() {
        return Err(format!(
            "{}: --frames {} needs a frame-number pattern in the output name, e.g. \
             out_%04d.png",
            output.path(None).display(),
            frames.unwrap_or(0)
        ));
    }
    for p in std::iter::once(output).chain(stats) {
        if frames.is_none() && p.has_pattern() {
            return Err(format!(
                "{}: a frame-number pattern without --frames",
                p.path(None).display()
            ));
        }
    }
    if let Some(s) = stats {
        if rendered > 1 && !s.has_pattern() {
            return Err(format!(
                "{}: --stats for {rendered} frames needs a frame-number pattern too, e.g. \
                 stats_%04d.json",
                s.path(None).display()
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_name_each_frame() {
        let p = Pattern::parse(Path::new("out/f_%04d.png")).unwrap();
        assert!(p.has_pattern());
        assert_eq!(p.path(Some(7)), PathBuf::from("out/f_0007.png"));
        assert_eq!(p.path(Some(12345)), PathBuf::from("out/f_12345.png"));
        let p = Pattern::parse(Path::new("%d-x.exr")).unwrap();
        assert_eq!(p.path(Some(3)), PathBuf::from("3-x.exr"));
        let p = Pattern::parse(Path::new("plain.png")).unwrap();
        assert!(!p.has_pattern());
        assert_eq!(p.path(Some(3)), PathBuf::from("plain.png"));
        for bad in [
            "a%s.png",
            "a%4d.png",
            "a%.png",
            "a%d%d.png",
            "a%010d.png",
            "50%",
        ] {
            assert!(Pattern::parse(Path::new(bad)).is_err(), "{bad}");
        }
    }

    #[test]
    fn frames_turn_by_equal_steps_short_of_a_full_turn() {
        let all = frames_to_render(Some(4), 360.0, None);
        let deg: Vec<f64> = all.iter().map(|f| f.degrees).collect();
        assert_eq!(deg, [0.0, 90.0, 180.0, 270.0]);
        assert_eq!(all[3].index, Some(3));
        assert_eq!(frames_to_render(Some(4), 360.0, Some(2)), [all[2]]);
        assert_eq!(
            frames_to_render(None, 0.0, None),
            [Frame {
                index: None,
                degrees: 0.0
            }]
        );
    }

    #[test]
    fn names_must_fit_the_frames() {
        let p = |s: &str| Pattern::parse(Path::new(s)).unwrap();
        assert!(check_names(&p("a.png"), None, None, 1).is_ok());
        assert!(check_names(&p("a.png"), None, Some(1), 1).is_ok());
        let e = check_names(&p("a.png"), None, Some(3), 1).unwrap_err();
        assert!(e.contains("pattern"), "{e}");
        assert!(check_names(&p("a%d.png"), None, None, 1).is_err());
        assert!(check_names(&p("a%d.png"), Some(&p("s.json")), Some(3), 1).is_ok());
        assert!(check_names(&p("a%d.png"), Some(&p("s.json")), Some(3), 3).is_err());
        assert!(check_names(&p("a%d.png"), Some(&p("s%d.json")), Some(3), 3).is_ok());
        assert!(check_names(&p("a.png"), Some(&p("s%d.json")), None, 1).is_err());
    }
}
