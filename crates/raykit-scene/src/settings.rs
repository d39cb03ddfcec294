//! Image, rendering and animation settings.
//!
//! Options may come anywhere in the file (coin.ray sets `starttime` last);
//! when one is given twice the last one counts. Every setting records
//! where it was set, so the linter can tell a default from a choice.
//!
//! Animation (Guide, appendix B, and rayshade's `RSStartFrame`): frame `f`
//! starts at `starttime + f * framelength`; the shutter is then open for
//! `shutter` units of time, and each ray samples one moment in
//! `[start, start + shutter]`. `time` is that moment and `frame` the frame
//! number, constant over the frame (so `frame` causes no motion blur). The
//! defaults render one frame (`frames 1`) at time 0 with the shutter open
//! for an instant (0: no blur), frames 1 unit apart. The scene's values
//! are those at the start of the frame it was built for.

use glam::DVec3;
use raykit_diagnostics::Diagnostic;
use raykit_parser::ast::{self, FilterKind, ItemKind, SmolStr};
use raykit_span::Span;

use crate::build::Builder;
use crate::convention::Defaults;
use crate::eval::format_like_printf;

/// A value that the file may set, with where it did.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Setting<T> {
    pub value: T,
    /// The item that set it; `None` when the value is the default.
    pub set_at: Option<Span>,
}

impl<T> Setting<T> {
    pub fn default_value(value: T) -> Self {
        Setting {
            value,
            set_at: None,
        }
    }

    pub fn is_set(&self) -> bool {
        self.set_at.is_some()
    }
}

#[derive(Clone, PartialEq, Debug)]
pub struct Report {
    pub verbose: bool,
    pub quiet: bool,
    /// How many scanlines between progress reports.
    pub lines: i32,
    pub file: Option<SmolStr>,
}

#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Filter {
    pub kind: FilterKind,
    pub width: f64,
}

#[derive(Clone, PartialEq, Debug)]
pub struct RenderSettings {
    /// `screen` (or `resolution`): pixels across, pixels up.
    pub screen: Setting<[i32; 2]>,
    /// min x, max x, min y, max y; `None`: the whole screen.
    pub window: Setting<Option<[i32; 4]>>,
    /// left, right, bottom, top, as fractions of the window.
    pub crop: Setting<[f64; 4]>,
    pub background: Setting<DVec3>,
    pub outfile: Setting<Option<SmolStr>>,
    pub report: Setting<Report>,
    pub max_depth: Setting<i32>,
    /// The square root of the samples per pixel.
    pub samples: Setting<i32>,
    pub jitter: Setting<bool>,
    pub filter: Setting<Filter>,
    pub contrast: Setting<DVec3>,
    pub cutoff: Setting<DVec3>,
    /// Every `shadowtransp`: each one flips whether transparent objects
    /// let light through to what they shadow.
    pub shadowtransp: Vec<Span>,
}

impl RenderSettings {
    pub(crate) fn new(defaults: &Defaults) -> Self {
        RenderSettings {
            screen: Setting::default_value(defaults.screen),
            window: Setting::default_value(None),
            crop: Setting::default_value(defaults.crop),
            background: Setting::default_value(defaults.background),
            outfile: Setting::default_value(None),
            report: Setting::default_value(Report {
                verbose: false,
                quiet: false,
                lines: defaults.report_lines,
                file: None,
            }),
            max_depth: Setting::default_value(defaults.max_depth),
            samples: Setting::default_value(defaults.samples),
            jitter: Setting::default_value(defaults.jitter),
            filter: Setting::default_value(Filter {
                kind: FilterKind::Box,
                width: defaults.box_filter_width,
            }),
            contrast: Setting::default_value(defaults.contrast),
            cutoff: Setting::default_value(defaults.cutoff),
            shadowtransp: Vec::new(),
        }
    }

    /// Whether shadows are lightened by the transparent objects that cast
    /// them: yes by default, flipped by each `shadowtransp`.
    pub fn transparent_shadows(&self) -> bool {
        self.shadowtransp.iter().fold(true, |on, _| !on)
    }
}

#[derive(Clone, PartialEq, Debug)]
pub struct Animation {
    pub frames: Setting<i32>,
    pub start_time: Setting<f64>,
    pub shutter: Setting<f64>,
    pub frame_length: Setting<f64>,
    /// The frame the scene was built for.
    pub frame: u32,
    /// The start of that frame: the time at which animated values were
    /// evaluated.
    pub time: f64,
}

impl Animation {
    pub(crate) fn new(defaults: &Defaults, frame: u32) -> Self {
        Animation {
            frames: Setting::default_value(defaults.frames),
            start_time: Setting::default_value(defaults.start_time),
            shutter: Setting::default_value(defaults.shutter),
            frame_length: Setting::default_value(defaults.frame_length),
            frame,
            time: defaults.start_time,
        }
    }

    pub fn frame_start(&self, frame: u32) -> f64 {
        self.start_time.value + f64::from(frame) * self.frame_length.value
    }

    /// The moments the rays of `frame` sample: from its start for as long
    /// as the shutter is open.
    pub fn exposure(&self, frame: u32) -> (f64, f64) {
        let start = self.frame_start(frame);
        (start, start + self.shutter.value)
    }
}

/// What a `print` item printed.
#[derive(Clone, PartialEq, Debug)]
pub struct Print {
    pub value: f64,
    /// As rayshade prints it (`%f`).
    pub text: String,
    pub span: Span,
}

impl Builder {
    /// The options that are neither camera, light nor object.
    pub(crate) fn render_item(&mut self, item: &ast::Item) {
        let keyword = crate::build::keyword(&item.kind);
        match &item.kind {
            ItemKind::Screen { x, y } => {
                let screen = [self.integer(x, keyword), self.integer(y, keyword)];
                self.set(|s| &mut s.render.screen, screen, item, keyword);
            }
            ItemKind::Window(window) => {
                let ast::Window {
                    min_x,
                    max_x,
                    min_y,
                    max_y,
                } = &**window;
                let window = [min_x, max_x, min_y, max_y].map(|e| self.integer(e, keyword));
                self.set(|s| &mut s.render.window, Some(window), item, keyword);
            }
            ItemKind::Crop(crop) => {
                let ast::Crop {
                    left,
                    right,
                    bottom,
                    top,
                } = &**crop;
                let crop = [left, right, bottom, top].map(|e| self.number(e, keyword));
                self.set(|s| &mut s.render.crop, crop, item, keyword);
            }
            ItemKind::Background(color) => {
                let color = self.vector(color, keyword);
                self.set(|s| &mut s.render.background, color, item, keyword);
            }
            ItemKind::Outfile(name) => {
                self.set(
                    |s| &mut s.render.outfile,
                    Some(name.text.clone()),
                    item,
                    keyword,
                );
            }
            ItemKind::Report(written) => {
                let ast::Report {
                    verbose,
                    quiet,
                    lines,
                    file,
                } = &**written;
                let mut report = self.scene.render.report.value.clone();
                report.verbose |= verbose;
                report.quiet |= quiet;
                if let Some(lines) = lines {
                    report.lines = self.integer(lines, keyword);
                }
                if let Some(file) = file {
                    report.file = Some(file.text.clone());
                }
                self.set(|s| &mut s.render.report, report, item, keyword);
            }
            ItemKind::Maxdepth(depth) => {
                let depth = self.integer(depth, keyword);
                self.set(|s| &mut s.render.max_depth, depth, item, keyword);
            }
            ItemKind::Sample { samples, jitter } => {
                let samples = self.integer(samples, keyword);
                self.set(|s| &mut s.render.samples, samples, item, keyword);
                if let Some(jitter) = jitter {
                    self.scene.render.jitter = Setting {
                        value: *jitter,
                        set_at: Some(item.span),
                    };
                }
            }
            ItemKind::Filter { kind, width } => {
                let width = match (width, kind) {
                    (Some(width), _) => self.number(width, keyword),
                    (None, FilterKind::Box) => self.defaults.box_filter_width,
                    (None, FilterKind::Gauss) => self.defaults.gauss_filter_width,
                };
                self.set(
                    |s| &mut s.render.filter,
                    Filter { kind: *kind, width },
                    item,
                    keyword,
                );
            }
            ItemKind::Contrast(color) => {
                let contrast = self.vector(color, keyword);
                self.set(|s| &mut s.render.contrast, contrast, item, keyword);
            }
            ItemKind::Cutoff(intensity) => {
                let cutoff = self.intensity(intensity, keyword);
                self.set(|s| &mut s.render.cutoff, cutoff, item, keyword);
            }
            ItemKind::Shadowtransp => self.scene.render.shadowtransp.push(item.span),
            ItemKind::Frames(frames) => {
                let frames = self.integer(frames, keyword);
                self.set(|s| &mut s.animation.frames, frames, item, keyword);
            }
            ItemKind::Starttime(e) => {
                let time = self.number(e, keyword);
                self.set(|s| &mut s.animation.start_time, time, item, keyword);
            }
            ItemKind::Shutter(e) => {
                let shutter = self.number(e, keyword);
                self.set(|s| &mut s.animation.shutter, shutter, item, keyword);
            }
            ItemKind::Framelength(e) => {
                let length = self.number(e, keyword);
                self.set(|s| &mut s.animation.frame_length, length, item, keyword);
            }
            ItemKind::Print(e) => {
                let value = self.number(e, keyword);
                self.scene.prints.push(Print {
                    value,
                    text: format_like_printf(value),
                    span: item.span,
                });
            }
            _ => {}
        }
    }

    /// Sets a setting, warning when the file already did.
    pub(crate) fn set<T>(
        &mut self,
        setting: impl FnOnce(&mut crate::Scene) -> &mut Setting<T>,
        value: T,
        item: &ast::Item,
        keyword: &str,
    ) {
        let setting = setting(&mut self.scene);
        if let Some(previous) = setting.set_at {
            self.diagnostics.push(
                Diagnostic::warning(
                    "repeated-setting",
                    item.keyword,
                    format!("`{keyword}` is set again; the last one counts"),
                )
                .with_related(previous, "set before here"),
            );
        }
        *setting = Setting {
            value,
            set_at: Some(item.span),
        };
    }
}
