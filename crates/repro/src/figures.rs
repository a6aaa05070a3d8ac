//! The figures of the paper, drawn with plotters, shared by the reproduction and the
//! `omaco plot` command.
//!
//! Every function takes a `stem` (the output path without extension) and writes
//! `stem.svg` and `stem.png` (creating the parent folder), both drawn by the same code,
//! generic over the plotters backend, so the two files are the same picture. Text uses
//! the embedded DejaVu Sans (registered with plotters' ab_glyph renderer), so a PNG
//! renders the same on a machine without system fonts; the SVG names the same family.
//!
//! | function | paper figure |
//! |---|---|
//! | [`graph`] | 3, 9: the discretised graph |
//! | [`paths`] | 4, 6, 10: node against step, one line per UAV |
//! | [`timeline`] | extra: steps against UAVs, every task-node visit marked |
//! | [`periods`] | 5, 7, 11: actual periods against expected periods |
//! | [`convergence`] | 8: best J per iteration |
//! | [`scatter`], [`lines`] | extra: point clouds, sensitivity sweeps |
//!
//! Empty input never panics: an empty plan, a node without periods or a series without
//! a finite value gives an empty chart with its axes, legend and title.

use std::ffi::OsString;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use omaco_model::{Evaluation, Instance, Plan};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, register_font};
use plotters_backend::{BackendColor, BackendCoord, BackendTextStyle, DrawingErrorKind};

/// Width of every figure in pixels (SVG user units and PNG pixels).
pub const WIDTH: u32 = 900;
/// Height of every figure in pixels.
pub const HEIGHT: u32 = 650;
/// The font family of all text, embedded and registered under this name.
pub const FONT_FAMILY: &str = "DejaVu Sans";

static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The two files a figure function wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Written {
    pub svg: PathBuf,
    pub png: PathBuf,
}

/// Why a figure could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FigureError {
    #[error("cannot write {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot draw the figure: {0}")]
    Draw(String),
    #[error("cannot encode {path}: {message}")]
    Encode { path: String, message: String },
    #[error("the embedded font {0} cannot be loaded")]
    Font(&'static str),
}

// ---------------------------------------------------------------------------------------
// Public figures.

/// The discretised graph (paper Fig. 3 / 9): edges as blue lines, virtual nodes as small
/// green dots, task nodes as red discs with their labels, in metres at equal aspect.
pub fn graph(instance: &Instance, title: &str, stem: &Path) -> Result<Written, FigureError> {
    write(&GraphFigure { instance, title }, stem)
}

/// The paths of a plan (paper Fig. 4 / 6 / 10): step k on x, task node on y (one row per
/// task node, tick labels the node labels, thinned to fit), one line per UAV through its
/// visits (dots). Virtual nodes have no rows: between two visits the line runs straight,
/// i.e. along the edge at constant speed.
pub fn paths(
    instance: &Instance,
    plan: &Plan,
    title: &str,
    stem: &Path,
) -> Result<Written, FigureError> {
    write(
        &PathsFigure {
            instance,
            plan,
            title,
        },
        stem,
    )
}

/// The routes over time: step k on x, one row per UAV, a tick at every arrival at a task
/// node, red where the node had waited longer than its period T_i, the node's label above
/// the tick where it fits beside the labels already drawn.
pub fn timeline(
    instance: &Instance,
    plan: &Plan,
    title: &str,
    stem: &Path,
) -> Result<Written, FigureError> {
    write(
        &TimelineFigure {
            instance,
            plan,
            title,
        },
        stem,
    )
}

/// Actual periods of each task node against its expected period T_i (paper Fig. 5 / 7 /
/// 11). Periods above T_i are drawn in a distinct colour.
pub fn periods(
    instance: &Instance,
    eval: &Evaluation,
    title: &str,
    stem: &Path,
) -> Result<Written, FigureError> {
    write(
        &PeriodsFigure {
            instance,
            eval,
            title,
        },
        stem,
    )
}

/// Best J per iteration (paper Fig. 8), one line per planner; non-finite values (no
/// feasible plan yet) are skipped.
pub fn convergence(
    series: &[(String, Vec<f64>)],
    title: &str,
    stem: &Path,
) -> Result<Written, FigureError> {
    let series: Vec<(String, Vec<(f64, f64)>)> = series
        .iter()
        .map(|(name, ys)| {
            let pts = ys
                .iter()
                .enumerate()
                .map(|(i, &y)| ((i + 1) as f64, y))
                .collect();
            (name.clone(), pts)
        })
        .collect();
    write(
        &XyFigure {
            series: &series,
            x_label: "iteration",
            y_label: "best J",
            title,
            kind: XyKind::Convergence,
        },
        stem,
    )
}

/// Point clouds, one colour and legend entry per cloud; non-finite points are skipped.
pub fn scatter(
    clouds: &[(String, Vec<(f64, f64)>)],
    x_label: &str,
    y_label: &str,
    title: &str,
    stem: &Path,
) -> Result<Written, FigureError> {
    write(
        &XyFigure {
            series: clouds,
            x_label,
            y_label,
            title,
            kind: XyKind::Scatter,
        },
        stem,
    )
}

/// Lines with markers (sensitivity sweeps), one per series; a non-finite point breaks
/// its line.
pub fn lines(
    series: &[(String, Vec<(f64, f64)>)],
    x_label: &str,
    y_label: &str,
    title: &str,
    stem: &Path,
) -> Result<Written, FigureError> {
    write(
        &XyFigure {
            series,
            x_label,
            y_label,
            title,
            kind: XyKind::Lines,
        },
        stem,
    )
}

// ---------------------------------------------------------------------------------------
// Plumbing: one drawing, two backends.

/// A drawing error of either backend, as text.
struct DrawErr(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawErr {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawErr(e.to_string())
    }
}

type Drawn = Result<(), DrawErr>;

/// A figure, drawable on any backend.
trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn;
}

fn ensure_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        // "sans-serif" too, so that any default text of plotters finds a font.
        [FONT_FAMILY, "sans-serif"]
            .iter()
            .all(|name| register_font(name, FontStyle::Normal, FONT_BYTES).is_ok())
    });
    if ok {
        Ok(())
    } else {
        Err(FigureError::Font(FONT_FAMILY))
    }
}

fn with_extension(stem: &Path, ext: &str) -> PathBuf {
    let mut s = OsString::from(stem.as_os_str());
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> FigureError + '_ {
    move |source| FigureError::Io {
        path: path.display().to_string(),
        source,
    }
}

fn write(figure: &impl Figure, stem: &Path) -> Result<Written, FigureError> {
    ensure_font()?;
    let svg = with_extension(stem, "svg");
    let png = with_extension(stem, "png");
    if let Some(parent) = stem.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(io_error(parent))?;
    }

    let mut text = String::new();
    {
        let root = Vector(SVGBackend::with_string(&mut text, (WIDTH, HEIGHT))).into_drawing_area();
        figure.draw(&root).map_err(|e| FigureError::Draw(e.0))?;
        root.present()
            .map_err(|e| FigureError::Draw(e.to_string()))?;
    }
    std::fs::write(&svg, text).map_err(io_error(&svg))?;

    let mut pixels = vec![255u8; WIDTH as usize * HEIGHT as usize * 3];
    {
        let root =
            Raster(BitMapBackend::with_buffer(&mut pixels, (WIDTH, HEIGHT))).into_drawing_area();
        figure.draw(&root).map_err(|e| FigureError::Draw(e.0))?;
        root.present()
            .map_err(|e| FigureError::Draw(e.to_string()))?;
    }
    encode_png(&png, &pixels)?;
    Ok(Written { svg, png })
}

fn encode_png(path: &Path, rgb: &[u8]) -> Result<(), FigureError> {
    let file = std::fs::File::create(path).map_err(io_error(path))?;
    let encode = |e: png::EncodingError| match e {
        png::EncodingError::IoError(source) => FigureError::Io {
            path: path.display().to_string(),
            source,
        },
        other => FigureError::Encode {
            path: path.display().to_string(),
            message: other.to_string(),
        },
    };
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), WIDTH, HEIGHT);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(encode)?;
    writer.write_image_data(rgb).map_err(encode)?;
    writer.finish().map_err(encode)
}

// ---------------------------------------------------------------------------------------
// Text: one layout for both backends.
//
// plotters' SVG backend writes `font-size = size / 1.24` (the em) with a baseline shift per
// vertical anchor, and its ab_glyph raster text drops each glyph's side bearing (letters
// run into each other). Both backends are wrapped here: text sizes come from the embedded
// font at that em, and the raster draws glyphs at their true positions, with the SVG's
// anchors, so the PNG and the SVG lay text out the same way.

/// The embedded font, parsed once.
fn font_ref() -> Option<&'static ab_glyph::FontRef<'static>> {
    static FONT: OnceLock<Option<ab_glyph::FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| ab_glyph::FontRef::try_from_slice(FONT_BYTES).ok())
        .as_ref()
}

/// The em in pixels of a plotters text size, as the SVG backend writes it.
fn em_of(size: f64) -> f32 {
    (size / 1.24) as f32
}

/// The scale at which ab_glyph draws glyphs one em of `em` pixels tall.
fn px_scale(font: &ab_glyph::FontRef<'_>, em: f32) -> ab_glyph::PxScale {
    use ab_glyph::Font;
    let per_em = font.units_per_em().unwrap_or(2048.0);
    ab_glyph::PxScale::from(em * font.height_unscaled() / per_em)
}

/// DejaVu Sans' x-height in em (1120 / 2048): the SVG's `0.5ex` baseline shifts.
const X_HEIGHT_EM: f32 = 0.547;

/// The advance width of `text` at em `em`, kerning included.
fn text_width(font: &ab_glyph::FontRef<'_>, em: f32, text: &str) -> f32 {
    use ab_glyph::{Font, ScaleFont};
    let sf = font.as_scaled(px_scale(font, em));
    let mut width = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = sf.glyph_id(c);
        if let Some(p) = prev {
            width += sf.kern(p, id);
        }
        width += sf.h_advance(id);
        prev = Some(id);
    }
    width
}

/// The size plotters gets for a text: its advance width and one em of height.
fn estimate<E: std::error::Error + Send + Sync, S: BackendTextStyle>(
    text: &str,
    style: &S,
) -> Result<(u32, u32), DrawingErrorKind<E>> {
    let font = font_ref()
        .ok_or_else(|| DrawingErrorKind::FontError(Box::new(FigureError::Font(FONT_FAMILY))))?;
    let em = em_of(style.size());
    Ok((text_width(font, em, text).ceil() as u32, em.round() as u32))
}

/// The SVG backend with text sizes from the embedded font.
struct Vector<'a>(SVGBackend<'a>);

/// The bitmap backend with text drawn by the embedded font at the SVG's em and anchors.
struct Raster<'a>(BitMapBackend<'a>);

macro_rules! forward_backend {
    ($t:ident, $inner:ty) => {
        impl<'a> DrawingBackend for $t<'a> {
            type ErrorType = <$inner as DrawingBackend>::ErrorType;
            fn get_size(&self) -> (u32, u32) {
                self.0.get_size()
            }
            fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
                self.0.ensure_prepared()
            }
            fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
                self.0.present()
            }
            fn draw_pixel(
                &mut self,
                point: BackendCoord,
                color: BackendColor,
            ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
                self.0.draw_pixel(point, color)
            }
            fn draw_line<S: plotters_backend::BackendStyle>(
                &mut self,
                from: BackendCoord,
                to: BackendCoord,
                style: &S,
            ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
                self.0.draw_line(from, to, style)
            }
            fn draw_rect<S: plotters_backend::BackendStyle>(
                &mut self,
                upper_left: BackendCoord,
                bottom_right: BackendCoord,
                style: &S,
                fill: bool,
            ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
                self.0.draw_rect(upper_left, bottom_right, style, fill)
            }
            fn draw_path<
                S: plotters_backend::BackendStyle,
                I: IntoIterator<Item = BackendCoord>,
            >(
                &mut self,
                path: I,
                style: &S,
            ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
                self.0.draw_path(path, style)
            }
            fn draw_circle<S: plotters_backend::BackendStyle>(
                &mut self,
                center: BackendCoord,
                radius: u32,
                style: &S,
                fill: bool,
            ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
                self.0.draw_circle(center, radius, style, fill)
            }
            fn fill_polygon<
                S: plotters_backend::BackendStyle,
                I: IntoIterator<Item = BackendCoord>,
            >(
                &mut self,
                vert: I,
                style: &S,
            ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
                self.0.fill_polygon(vert, style)
            }
            fn blit_bitmap(
                &mut self,
                pos: BackendCoord,
                size: (u32, u32),
                src: &[u8],
            ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
                self.0.blit_bitmap(pos, size, src)
            }
            fn estimate_text_size<S: BackendTextStyle>(
                &self,
                text: &str,
                style: &S,
            ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
                estimate(text, style)
            }
            fn draw_text<S: BackendTextStyle>(
                &mut self,
                text: &str,
                style: &S,
                pos: BackendCoord,
            ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
                $t::text(self, text, style, pos)
            }
        }
    };
}

forward_backend!(Vector, SVGBackend<'a>);
forward_backend!(Raster, BitMapBackend<'a>);

impl Vector<'_> {
    fn text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<<Self as DrawingBackend>::ErrorType>> {
        self.0.draw_text(text, style, pos)
    }
}

impl Raster<'_> {
    fn text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<<Self as DrawingBackend>::ErrorType>> {
        use ab_glyph::{Font, ScaleFont};
        let color = style.color();
        if color.alpha == 0.0 || text.is_empty() {
            return Ok(());
        }
        let font = font_ref()
            .ok_or_else(|| DrawingErrorKind::FontError(Box::new(FigureError::Font(FONT_FAMILY))))?;
        let em = em_of(style.size());
        let scale = px_scale(font, em);
        let sf = font.as_scaled(scale);
        let anchor = style.anchor();
        let width = text_width(font, em, text);
        let x0 = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -width / 2.0,
            HPos::Right => -width,
        };
        // Baseline below the anchor, as the SVG's dy of 0.76em / 0.5ex / -0.5ex.
        let baseline = match anchor.v_pos {
            VPos::Top => 0.76 * em,
            VPos::Center => 0.5 * X_HEIGHT_EM * em,
            VPos::Bottom => -0.5 * X_HEIGHT_EM * em,
        };
        let mut coverage: Vec<(i32, i32, f32)> = Vec::new();
        let mut caret = 0.0;
        let mut prev = None;
        for c in text.chars() {
            let id = sf.glyph_id(c);
            if let Some(p) = prev {
                caret += sf.kern(p, id);
            }
            let glyph = id.with_scale_and_position(scale, ab_glyph::point(x0 + caret, baseline));
            if let Some(outline) = font.outline_glyph(glyph) {
                let b = outline.px_bounds();
                let (bx, by) = (b.min.x as i32, b.min.y as i32);
                outline.draw(|x, y, cov| coverage.push((bx + x as i32, by + y as i32, cov)));
            }
            caret += sf.h_advance(id);
            prev = Some(id);
        }
        let transform = style.transform();
        for (x, y, cov) in coverage {
            let cov = cov.clamp(0.0, 1.0) as f64;
            if cov <= 0.0 {
                continue;
            }
            let (dx, dy) = transform.transform(x, y);
            let px = BackendColor {
                alpha: color.alpha * cov,
                rgb: color.rgb,
            };
            self.0.draw_pixel((pos.0 + dx, pos.1 + dy), px)?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// Style.

// plotters text sizes: the em is size / 1.24 (22.6, 17.7, 14.5, 15.3 and 14.5 px).
const TITLE_SIZE: f64 = 28.0;
const DESC_SIZE: f64 = 22.0;
const TICK_SIZE: f64 = 18.0;
const LEGEND_SIZE: f64 = 19.0;
const NODE_LABEL_SIZE: f64 = 18.0;

const TASK_RED: RGBColor = RGBColor(214, 39, 40);
const VIRTUAL_GREEN: RGBColor = RGBColor(44, 160, 44);
const EDGE_BLUE: RGBColor = RGBColor(31, 119, 180);
const PERIOD_BLUE: RGBColor = RGBColor(31, 119, 180);
const OVER_RED: RGBColor = RGBColor(214, 39, 40);
const BOUND_BLACK: RGBColor = RGBColor(40, 40, 40);
const GRID_BOLD: RGBColor = RGBColor(215, 215, 215);
const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);

/// Tableau 10, then darker companions, so that up to 20 series (the privacy front has 12)
/// never share a colour.
const PALETTE: [RGBColor; 20] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 128),
    RGBColor(128, 64, 0),
    RGBColor(0, 100, 0),
    RGBColor(128, 0, 0),
    RGBColor(75, 0, 130),
    RGBColor(0, 0, 0),
    RGBColor(199, 21, 133),
    RGBColor(85, 107, 47),
    RGBColor(255, 215, 0),
    RGBColor(0, 128, 128),
];

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(
        FontFamily::Name(FONT_FAMILY),
        size,
        FontStyle::Normal,
    ))
    .color(&BLACK)
}

const MARGIN: u32 = 14;
const X_LABEL_AREA: u32 = 58;
const Y_LABEL_AREA: u32 = 84;

// ---------------------------------------------------------------------------------------
// Title and legend strip.

/// How a legend entry is marked.
#[derive(Debug, Clone, Copy)]
enum Mark {
    /// A line.
    Line(RGBColor),
    /// A line with a dot on it.
    LineDot(RGBColor),
    /// A filled disc of this radius.
    Dot(RGBColor, i32),
    /// A short thick bar.
    Bar(RGBColor),
}

const MARK_WIDTH: i32 = 30;
const MARK_GAP: i32 = 8;
const ENTRY_GAP: i32 = 28;
const LEGEND_ROW: i32 = 28;

/// Fills the page white, draws the title (shrunk to fit) and a legend strip below it, and
/// returns the area left for the chart.
fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    legend: &[(String, Mark)],
) -> Result<DrawingArea<DB, Shift>, DrawErr> {
    root.fill(&WHITE)?;
    let (width, _) = root.dim_in_pixel();
    let mut size = TITLE_SIZE;
    while size > 11.0 && root.estimate_text_size(title, &font(size))?.0 + 24 > width {
        size -= 1.0;
    }
    let title_style = font(size).pos(Pos::new(HPos::Center, VPos::Top));
    root.draw(&Text::new(
        title.to_string(),
        (width as i32 / 2, 10),
        title_style,
    ))?;
    let title_h = (size * 1.25) as i32 + 16;
    let body = root.margin(title_h as u32, 0, 0, 0);
    if legend.is_empty() {
        return Ok(body);
    }

    // Lay the entries out in centred rows.
    let style = font(LEGEND_SIZE);
    let usable = width as i32 - 40;
    let mut rows: Vec<(i32, Vec<(usize, i32)>)> = vec![(0, Vec::new())];
    for (i, (label, _)) in legend.iter().enumerate() {
        let text_w = root.estimate_text_size(label, &style)?.0 as i32;
        let entry_w = MARK_WIDTH + MARK_GAP + text_w;
        let row = rows.last_mut().expect("one row at least");
        let needed = if row.1.is_empty() {
            entry_w
        } else {
            ENTRY_GAP + entry_w
        };
        if !row.1.is_empty() && row.0 + needed > usable {
            rows.push((entry_w, vec![(i, entry_w)]));
        } else {
            row.0 += needed;
            row.1.push((i, entry_w));
        }
    }
    let strip_h = rows.len() as i32 * LEGEND_ROW + 6;
    let (strip, rest) = body.split_vertically(strip_h);
    for (r, (row_w, entries)) in rows.iter().enumerate() {
        let y = r as i32 * LEGEND_ROW + LEGEND_ROW / 2;
        let mut x = (width as i32 - row_w) / 2;
        for &(i, entry_w) in entries {
            let (label, mark) = &legend[i];
            draw_mark(&strip, *mark, x, y)?;
            strip.draw(&Text::new(
                label.clone(),
                (x + MARK_WIDTH + MARK_GAP, y),
                style.pos(Pos::new(HPos::Left, VPos::Center)),
            ))?;
            x += entry_w + ENTRY_GAP;
        }
    }
    Ok(rest)
}

fn draw_mark<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    mark: Mark,
    x: i32,
    y: i32,
) -> Drawn {
    let mid = x + MARK_WIDTH / 2;
    match mark {
        Mark::Line(c) => area.draw(&PathElement::new(
            vec![(x, y), (x + MARK_WIDTH, y)],
            c.stroke_width(3),
        ))?,
        Mark::LineDot(c) => {
            area.draw(&PathElement::new(
                vec![(x, y), (x + MARK_WIDTH, y)],
                c.stroke_width(2),
            ))?;
            area.draw(&Circle::new((mid, y), 4, c.filled()))?;
        }
        Mark::Dot(c, r) => area.draw(&Circle::new((mid, y), r, c.filled()))?,
        Mark::Bar(c) => area.draw(&Rectangle::new(
            [(x + 2, y - 2), (x + MARK_WIDTH - 2, y + 2)],
            c.filled(),
        ))?,
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Ranges and ticks.

/// The finite min and max of some values.
fn finite_bounds(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// A range around `bounds` padded by `frac` of its extent on each side, never empty;
/// `fallback` when there is no value.
fn padded(bounds: Option<(f64, f64)>, frac: f64, fallback: (f64, f64)) -> Range<f64> {
    let (lo, hi) = bounds.unwrap_or(fallback);
    if hi - lo > 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        let pad = (hi - lo) * frac;
        (lo - pad)..(hi + pad)
    } else {
        let pad = (lo.abs() * 0.1).max(0.5);
        (lo - pad)..(hi + pad)
    }
}

/// A tick value without trailing zeros ("1000", "0.25", "1.5e-6").
fn number(v: &f64) -> String {
    let v = *v;
    if v == 0.0 {
        return "0".to_string();
    }
    if !(1e-3..1e7).contains(&v.abs()) {
        return format!("{v:e}");
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Tick positions 1..=n, thinned to at most `capacity` of them.
fn index_ticks(n: usize, capacity: usize) -> Vec<f64> {
    let step = n.div_ceil(capacity.max(1)).max(1);
    (1..=n).step_by(step).map(|i| i as f64).collect()
}

/// An f64 axis whose ticks are the given positions (task nodes at 1..=n), formatted by
/// the caller (plotters' own `WithKeyPoints` over f64 cannot take a label formatter).
#[derive(Debug, Clone)]
struct IndexAxis {
    range: Range<f64>,
    ticks: Vec<f64>,
    /// Grid lines at the positions whose labels were thinned out.
    light: Vec<f64>,
}

impl IndexAxis {
    /// Ticks at `ticks`, light grid lines at the other positions of 1..=n.
    fn new(range: Range<f64>, ticks: Vec<f64>, n: usize) -> Self {
        let light = if ticks.len() < n {
            (1..=n)
                .map(|i| i as f64)
                .filter(|v| !ticks.contains(v))
                .collect()
        } else {
            Vec::new()
        };
        IndexAxis {
            range,
            ticks,
            light,
        }
    }
}

impl Ranged for IndexAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let span = self.range.end - self.range.start;
        let t = (value - self.range.start) / span;
        limit.0 + (t * (limit.1 - limit.0) as f64).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.range.clone()
    }
}

/// The label of task node `i` (0-based), or its 1-based number when it has none.
fn node_label(instance: &Instance, i: usize) -> String {
    instance
        .labels
        .get(i)
        .cloned()
        .unwrap_or_else(|| (i + 1).to_string())
}

/// Formats a tick at an integer position 1..=n with its node label, "" elsewhere.
fn index_label(labels: &[String], v: f64) -> String {
    let i = v.round();
    if (v - i).abs() < 1e-6 && i >= 1.0 && (i as usize) <= labels.len() {
        labels[i as usize - 1].clone()
    } else {
        String::new()
    }
}

/// Splits a sequence of points into the runs of finite points.
fn finite_runs(points: impl IntoIterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for (x, y) in points {
        if x.is_finite() && y.is_finite() {
            cur.push((x, y));
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

// ---------------------------------------------------------------------------------------
// Fig. 3 / 9: the graph.

struct GraphFigure<'a> {
    instance: &'a Instance,
    title: &'a str,
}

impl Figure for GraphFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let inst = self.instance;
        let legend = [
            ("task node".to_string(), Mark::Dot(TASK_RED, 7)),
            ("virtual node".to_string(), Mark::Dot(VIRTUAL_GREEN, 3)),
            ("edge".to_string(), Mark::Line(EDGE_BLUE)),
        ];
        let area = frame(root, self.title, &legend)?;
        let pos = &inst.positions;
        let ok = |p: &[f64; 2]| p[0].is_finite() && p[1].is_finite();
        let xb = finite_bounds(pos.iter().filter(|p| ok(p)).map(|p| p[0]));
        let yb = finite_bounds(pos.iter().filter(|p| ok(p)).map(|p| p[1]));
        // Pad by a share of the larger extent, so labels fit on both axes.
        let extent = match (xb, yb) {
            (Some(x), Some(y)) => (x.1 - x.0).max(y.1 - y.0).max(1.0),
            _ => 1.0,
        };
        let pad = |b: Option<(f64, f64)>| {
            let (lo, hi) = b.unwrap_or((0.0, 0.0));
            (lo - 0.06 * extent, hi + 0.06 * extent)
        };
        let (mut x0, mut x1) = pad(xb);
        let (mut y0, mut y1) = pad(yb);

        // Equal aspect: widen the tighter axis to the metres per pixel of the other.
        let (pw, ph) = {
            let chart = chart_builder(&area).build_cartesian_2d(x0..x1, y0..y1)?;
            chart.plotting_area().dim_in_pixel()
        };
        let (pw, ph) = (pw.max(1) as f64, ph.max(1) as f64);
        let scale = ((x1 - x0) / pw).max((y1 - y0) / ph);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        x0 = cx - scale * pw / 2.0;
        x1 = cx + scale * pw / 2.0;
        y0 = cy - scale * ph / 2.0;
        y1 = cy + scale * ph / 2.0;

        let mut chart = chart_builder(&area).build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(font(TICK_SIZE))
            .axis_desc_style(font(DESC_SIZE))
            .bold_line_style(GRID_BOLD)
            .light_line_style(GRID_LIGHT)
            .max_light_lines(1)
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&number)
            .y_label_formatter(&number)
            .draw()?;

        let at = |v: u32| -> Option<(f64, f64)> {
            pos.get(v as usize).filter(|p| ok(p)).map(|p| (p[0], p[1]))
        };
        let edge_style = EDGE_BLUE.stroke_width(2);
        chart.draw_series(
            inst.adjacency
                .pairs()
                .into_iter()
                .filter_map(|(a, b)| Some(PathElement::new(vec![at(a)?, at(b)?], edge_style))),
        )?;
        let task_count = inst.task_count.min(pos.len());
        chart.draw_series(
            (task_count..pos.len())
                .filter_map(|v| at(v as u32))
                .map(|p| Circle::new(p, 2, VIRTUAL_GREEN.filled())),
        )?;
        // Smaller discs on big sites, so that neighbours stay apart.
        let radius = if task_count > 60 { 4 } else { 7 };
        chart.draw_series(
            (0..task_count)
                .filter_map(|v| at(v as u32))
                .map(|p| Circle::new(p, radius, TASK_RED.filled())),
        )?;
        let label_style = font(if task_count > 60 {
            NODE_LABEL_SIZE * 0.75
        } else {
            NODE_LABEL_SIZE
        });
        // Labels only where they fit: a label that would overlap one already drawn is
        // left out (on a big map most are; the viewer shows every label on demand).
        let mut placed: Vec<[i32; 4]> = Vec::new();
        for v in 0..task_count {
            let Some(p) = at(v as u32) else { continue };
            let label = node_label(inst, v);
            let (w, h) = area.estimate_text_size(&label, &label_style)?;
            let (w, h) = (w as i32, h as i32);
            let (dx, dy) = (radius + 1, -radius - 1 - h - 4);
            let (px, py) = chart.backend_coord(&p);
            let rect = [px + dx - 2, py + dy - 2, px + dx + w + 3, py + dy + h + 5];
            if !fits(&placed, rect) {
                continue;
            }
            placed.push(rect);
            chart.draw_series(std::iter::once(
                EmptyElement::at(p)
                    + Rectangle::new(
                        [(dx - 2, dy - 2), (dx + w + 3, dy + h + 5)],
                        WHITE.mix(0.8).filled(),
                    )
                    + Text::new(label, (dx, dy), label_style.clone()),
            ))?;
        }
        Ok(())
    }
}

/// Whether the pixel rectangle `r` ([x0, y0, x1, y1]) overlaps none of `placed`.
fn fits(placed: &[[i32; 4]], r: [i32; 4]) -> bool {
    placed
        .iter()
        .all(|q| r[2] <= q[0] || q[2] <= r[0] || r[3] <= q[1] || q[3] <= r[1])
}

fn chart_builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin(MARGIN)
        .margin_right(MARGIN + 14)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    b
}

// ---------------------------------------------------------------------------------------
// Fig. 4 / 6 / 10: the paths.

struct PathsFigure<'a> {
    instance: &'a Instance,
    plan: &'a Plan,
    title: &'a str,
}

/// The points of one UAV in the paths figure: (step k, row i + 1) at every step on task
/// node i. A virtual node has no row of its own (it is no task node): between two visits
/// the line runs straight from one row to the next, which is the UAV's position along
/// the edge at constant speed.
fn visit_points(path: &[u32], task_count: usize) -> Vec<(f64, f64)> {
    path.iter()
        .enumerate()
        .filter(|&(_, &v)| (v as usize) < task_count)
        .map(|(k0, &v)| ((k0 + 1) as f64, v as f64 + 1.0))
        .collect()
}

impl Figure for PathsFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let inst = self.instance;
        let uavs = self.plan.paths.len();
        let legend: Vec<(String, Mark)> = (0..uavs)
            .map(|m| (format!("UAV {}", m + 1), Mark::Line(colour(m))))
            .collect();
        let area = frame(root, self.title, &legend)?;
        let n = inst.task_count;
        let steps = self.plan.paths.iter().map(Vec::len).max().unwrap_or(0);
        let x_pad = (steps as f64 * 0.01).max(0.5);
        let x_range = (1.0 - x_pad)..(steps.max(1) as f64 + x_pad);
        let y_range = 0.5..(n.max(1) as f64 + 0.5);
        let labels: Vec<String> = (0..n).map(|i| node_label(inst, i)).collect();
        let (_, area_h) = area.dim_in_pixel();
        let plot_h = area_h.saturating_sub(2 * MARGIN + X_LABEL_AREA) as usize;
        let ticks = index_ticks(n, (plot_h / 20).max(1));
        let tick_count = ticks.len().max(1);
        // Room for the widest node label and the axis name beside it.
        let tick_style = font(TICK_SIZE);
        let mut label_w = 0;
        for &t in &ticks {
            let l = index_label(&labels, t);
            label_w = label_w.max(area.estimate_text_size(&l, &tick_style)?.0);
        }
        let mut builder = chart_builder(&area);
        builder.y_label_area_size(Y_LABEL_AREA.max(label_w + 50).min(WIDTH / 3));
        let mut chart = builder.build_cartesian_2d(x_range, IndexAxis::new(y_range, ticks, n))?;
        let fmt = |v: &f64| index_label(&labels, *v);
        chart
            .configure_mesh()
            .x_desc("step k")
            .y_desc("task node")
            .label_style(tick_style)
            .axis_desc_style(font(DESC_SIZE))
            .bold_line_style(GRID_BOLD)
            .light_line_style(GRID_LIGHT)
            .max_light_lines(1)
            .x_labels(steps.clamp(1, 10))
            .y_labels(tick_count)
            .x_label_formatter(&number)
            .y_label_formatter(&fmt)
            .draw()?;

        // Thinner lines when there are many steps, so crossings stay readable.
        let width = if steps > 2000 { 1 } else { 2 };
        for (m, path) in self.plan.paths.iter().enumerate() {
            let c = colour(m);
            let points = visit_points(path, n);
            chart.draw_series(LineSeries::new(
                points.iter().copied(),
                c.mix(0.55).stroke_width(width),
            ))?;
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// The timeline.

/// One arrival at a task node: UAV, step k (1-based), node, and whether the node had
/// waited longer than its period (since its last occupied step, or since k = 1).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Arrival {
    uav: usize,
    step: usize,
    node: usize,
    late: bool,
}

fn arrivals(inst: &Instance, plan: &Plan) -> Vec<Arrival> {
    let n = inst.task_count;
    let steps = plan.paths.iter().map(Vec::len).max().unwrap_or(0);
    let mut last = vec![1usize; n];
    let mut out = Vec::new();
    for k in 1..=steps {
        for (m, path) in plan.paths.iter().enumerate() {
            let Some(&v) = path.get(k - 1) else { continue };
            let i = v as usize;
            if i >= n {
                continue;
            }
            if k == 1 || path[k - 2] != v {
                let period = inst.periods.get(i).copied().unwrap_or(f64::INFINITY);
                let waited = (k - last[i]) as f64 * inst.step_seconds;
                out.push(Arrival {
                    uav: m,
                    step: k,
                    node: i,
                    late: waited > period * (1.0 + 1e-12),
                });
            }
        }
        for path in &plan.paths {
            if let Some(&v) = path.get(k - 1)
                && (v as usize) < n
            {
                last[v as usize] = k;
            }
        }
    }
    out
}

struct TimelineFigure<'a> {
    instance: &'a Instance,
    plan: &'a Plan,
    title: &'a str,
}

impl Figure for TimelineFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let inst = self.instance;
        let uavs = self.plan.paths.len();
        let legend = [
            (
                "visit of a task node (label where it fits)".to_string(),
                Mark::Bar(EDGE_BLUE),
            ),
            ("visit after more than T_i".to_string(), Mark::Bar(OVER_RED)),
        ];
        let area = frame(root, self.title, &legend)?;
        let steps = self.plan.paths.iter().map(Vec::len).max().unwrap_or(0);
        let x_pad = (steps as f64 * 0.01).max(0.5);
        let x_range = (1.0 - x_pad)..(steps.max(1) as f64 + x_pad);
        let y_range = 0.4..(uavs.max(1) as f64 + 0.6);
        let labels: Vec<String> = (0..uavs).map(|m| format!("UAV {}", m + 1)).collect();
        let ticks = index_ticks(uavs, 40);
        let tick_count = ticks.len().max(1);
        let mut chart = chart_builder(&area)
            .build_cartesian_2d(x_range, IndexAxis::new(y_range, ticks, uavs))?;
        let fmt = |v: &f64| index_label(&labels, *v);
        chart
            .configure_mesh()
            .x_desc("step k")
            .y_desc("UAV")
            .label_style(font(TICK_SIZE))
            .axis_desc_style(font(DESC_SIZE))
            .bold_line_style(GRID_BOLD)
            .light_line_style(GRID_LIGHT)
            .max_light_lines(1)
            .x_labels(steps.clamp(1, 10))
            .y_labels(tick_count)
            .x_label_formatter(&number)
            .y_label_formatter(&fmt)
            .disable_y_mesh()
            .draw()?;
        // Row lines, ticks, and labels where they fit.
        let half = 0.28;
        for m in 0..uavs {
            let y = m as f64 + 1.0;
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(1.0, y), (steps.max(1) as f64, y)],
                GRID_BOLD.stroke_width(1),
            )))?;
        }
        let label_size = if uavs > 6 {
            TICK_SIZE * 0.6
        } else {
            TICK_SIZE * 0.75
        };
        let label_style = font(label_size).pos(Pos::new(HPos::Center, VPos::Bottom));
        let mut placed: Vec<[i32; 4]> = Vec::new();
        let all = arrivals(inst, self.plan);
        for a in &all {
            let y = a.uav as f64 + 1.0;
            let c = if a.late { OVER_RED } else { colour(a.uav) };
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(a.step as f64, y - half), (a.step as f64, y + half)],
                c.stroke_width(2),
            )))?;
        }
        for a in &all {
            let y = a.uav as f64 + 1.0 + half;
            let label = node_label(inst, a.node);
            let (w, h) = area.estimate_text_size(&label, &label_style)?;
            let (px, py) = chart.backend_coord(&(a.step as f64, y));
            let (w, h) = (w as i32, h as i32);
            let rect = [px - w / 2 - 1, py - h - 3, px + w / 2 + 1, py];
            if !fits(&placed, rect) {
                continue;
            }
            placed.push(rect);
            chart.draw_series(std::iter::once(Text::new(
                label,
                (a.step as f64, y),
                label_style.clone(),
            )))?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// Fig. 5 / 7 / 11: periods.

struct PeriodsFigure<'a> {
    instance: &'a Instance,
    eval: &'a Evaluation,
    title: &'a str,
}

impl Figure for PeriodsFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let inst = self.instance;
        let unvisited: Vec<usize> = self
            .eval
            .per_node
            .iter()
            .filter(|s| s.visits == 0)
            .map(|s| s.index)
            .collect();
        let mut legend = vec![
            ("actual period".to_string(), Mark::Dot(PERIOD_BLUE, 5)),
            ("expected period T_i".to_string(), Mark::Bar(BOUND_BLACK)),
            ("over T_i".to_string(), Mark::Dot(OVER_RED, 5)),
        ];
        // A node with no visit has no period to draw; without a mark it would look
        // punctual.
        if !unvisited.is_empty() {
            legend.push((
                format!("never visited ({} nodes)", unvisited.len()),
                Mark::Line(OVER_RED),
            ));
        }
        let area = frame(root, self.title, &legend)?;
        let n = inst.task_count.max(
            self.eval
                .per_node
                .iter()
                .map(|s| s.index + 1)
                .max()
                .unwrap_or(0),
        );
        let labels: Vec<String> = (0..n).map(|i| node_label(inst, i)).collect();
        let bound = |i: usize| inst.periods.get(i).copied().unwrap_or(f64::NAN);

        let top = finite_bounds(
            self.eval
                .per_node
                .iter()
                .flat_map(|s| s.periods.iter().copied())
                .chain((0..n).map(bound)),
        )
        .map_or(1.0, |(_, hi)| hi.max(0.0))
        .max(1e-9);
        let y_range = 0.0..top * 1.1;
        let x_range = 0.4..(n.max(1) as f64 + 0.6);

        let (area_w, _) = area.dim_in_pixel();
        let plot_w = area_w.saturating_sub(2 * MARGIN + 14 + Y_LABEL_AREA) as usize;
        let tick_style = font(TICK_SIZE);
        let mut label_w = 10;
        for l in &labels {
            label_w = label_w.max(area.estimate_text_size(l, &tick_style)?.0 as usize);
        }
        let ticks = index_ticks(n, (plot_w / (label_w + 12)).max(1));
        let tick_count = ticks.len().max(1);
        let mut chart =
            chart_builder(&area).build_cartesian_2d(IndexAxis::new(x_range, ticks, n), y_range)?;
        let fmt = |v: &f64| index_label(&labels, *v);
        chart
            .configure_mesh()
            .x_desc("task node")
            .y_desc("period (s)")
            .label_style(tick_style.clone())
            .axis_desc_style(font(DESC_SIZE))
            .bold_line_style(GRID_BOLD)
            .light_line_style(GRID_LIGHT)
            .max_light_lines(1)
            .x_labels(tick_count)
            .y_labels(10)
            .x_label_formatter(&fmt)
            .y_label_formatter(&number)
            .draw()?;

        // T_i bars.
        let half = 0.38;
        chart.draw_series((0..n).filter(|&i| bound(i).is_finite()).map(|i| {
            let x = i as f64 + 1.0;
            PathElement::new(
                vec![(x - half, bound(i)), (x + half, bound(i))],
                BOUND_BLACK.stroke_width(3),
            )
        }))?;
        // Periods, spread within the node's slot in step order.
        let radius = if n > 40 { 2 } else { 4 };
        for s in &self.eval.per_node {
            let t = bound(s.index);
            let count = s.periods.len();
            let x0 = s.index as f64 + 1.0;
            chart.draw_series(
                s.periods
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| p.is_finite())
                    .map(|(j, &p)| {
                        let off = if count > 1 {
                            -0.25 + 0.5 * j as f64 / (count - 1) as f64
                        } else {
                            0.0
                        };
                        let over = t.is_finite() && p > t + 1e-9 * t.abs().max(1.0);
                        let c = if over { OVER_RED } else { PERIOD_BLUE };
                        Circle::new((x0 + off, p), radius, c.filled())
                    }),
            )?;
        }
        chart.draw_series(unvisited.iter().map(|&i| {
            let x = i as f64 + 1.0;
            PathElement::new(vec![(x, 0.0), (x, top * 1.1)], OVER_RED.stroke_width(3))
        }))?;
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// Fig. 8 and the x-y charts.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum XyKind {
    Convergence,
    Scatter,
    Lines,
}

struct XyFigure<'a> {
    series: &'a [(String, Vec<(f64, f64)>)],
    x_label: &'a str,
    y_label: &'a str,
    title: &'a str,
    kind: XyKind,
}

impl Figure for XyFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let legend: Vec<(String, Mark)> = self
            .series
            .iter()
            .enumerate()
            .map(|(i, (name, _))| {
                let mark = match self.kind {
                    XyKind::Convergence => Mark::Line(colour(i)),
                    XyKind::Scatter => Mark::Dot(colour(i), 5),
                    XyKind::Lines => Mark::LineDot(colour(i)),
                };
                (name.clone(), mark)
            })
            .collect();
        let area = frame(root, self.title, &legend)?;
        let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
        let all = || {
            self.series
                .iter()
                .flat_map(|(_, pts)| pts.iter().filter(finite))
        };
        let xb = finite_bounds(all().map(|p| p.0));
        let yb = finite_bounds(all().map(|p| p.1));
        let x_range = match self.kind {
            // Iterations: from 1 to the longest series, whatever was finite.
            XyKind::Convergence => {
                let last = self.series.iter().map(|(_, p)| p.len()).max().unwrap_or(1);
                padded(Some((1.0, last.max(1) as f64)), 0.02, (1.0, 1.0))
            }
            _ => padded(xb, 0.05, (0.0, 1.0)),
        };
        let y_range = padded(yb, 0.08, (0.0, 1.0));
        let mut chart = chart_builder(&area).build_cartesian_2d(x_range, y_range)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .label_style(font(TICK_SIZE))
            .axis_desc_style(font(DESC_SIZE))
            .bold_line_style(GRID_BOLD)
            .light_line_style(GRID_LIGHT)
            .max_light_lines(1)
            .x_labels(10)
            .y_labels(10)
            .x_label_formatter(&number)
            .y_label_formatter(&number)
            .draw()?;
        for (i, (_, pts)) in self.series.iter().enumerate() {
            let c = colour(i);
            match self.kind {
                XyKind::Scatter => {
                    chart.draw_series(
                        pts.iter()
                            .filter(finite)
                            .map(|&p| Circle::new(p, 4, c.mix(0.75).filled())),
                    )?;
                }
                XyKind::Convergence | XyKind::Lines => {
                    for run in finite_runs(pts.iter().copied()) {
                        // A lone finite point has no line: mark it.
                        let marked = self.kind == XyKind::Lines || run.len() == 1;
                        if marked {
                            chart
                                .draw_series(run.iter().map(|&p| Circle::new(p, 4, c.filled())))?;
                        }
                        chart.draw_series(LineSeries::new(run, c.stroke_width(2)))?;
                    }
                }
            }
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use omaco_graph::{Discretised, EdgeInput, Node, Topology};
    use omaco_model::{CostSettings, evaluate};

    /// Three task nodes, edges cut into 40 m segments: 1 - 2 (80 m, 2 segments, virtual
    /// node 3), 2 - 3 (200 m, 5 segments, virtual nodes 4..=7) and 1 - 3 (215 m, 5
    /// segments, virtual nodes 8..=11).
    fn tiny() -> Instance {
        let node = |id: &str, x: f64, y: f64| Node {
            id: id.into(),
            x,
            y,
        };
        let nodes = vec![
            node("1", 0.0, 0.0),
            node("2", 80.0, 0.0),
            node("3", 80.0, 200.0),
        ];
        let e = |a, b| EdgeInput { a, b, length: None };
        let topo = Topology::new(nodes, &[e(0, 1), e(1, 2), e(0, 2)]).unwrap();
        let graph = Discretised::new(&topo, 40.0).unwrap();
        Instance::from_discretised(
            "tiny",
            &graph,
            vec!["1".into(), "2".into(), "3".into()],
            vec![60.0, 80.0, 100.0],
            5.0,
            24,
            vec![0, 2],
            CostSettings::default(),
        )
    }

    /// A plan that walks the tiny graph: each UAV follows chains from task to task.
    fn walk_plan(inst: &Instance) -> Plan {
        let adj = &inst.adjacency;
        let mut paths = Vec::new();
        for (m, &s) in inst.starts.iter().enumerate() {
            let mut path = vec![s];
            let (mut prev, mut cur) = (u32::MAX, s);
            let mut turn = m;
            while path.len() < inst.horizon {
                let nb = adj.neighbours(cur);
                let next = if inst.is_task(cur) {
                    turn += 1;
                    nb[turn % nb.len()]
                } else {
                    *nb.iter().find(|&&w| w != prev).unwrap()
                };
                prev = cur;
                cur = next;
                path.push(cur);
            }
            paths.push(path);
        }
        Plan::new(paths)
    }

    fn check(w: &Written, title: &str) {
        let svg = std::fs::read_to_string(&w.svg).unwrap();
        assert!(!svg.is_empty());
        assert!(svg.contains(title), "SVG lacks its title {title:?}");
        assert!(
            svg.contains(FONT_FAMILY),
            "SVG text is not in {FONT_FAMILY}"
        );
        let bytes = std::fs::read(&w.png).unwrap();
        assert!(!bytes.is_empty());
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (WIDTH, HEIGHT));
        let px = &buf[..info.buffer_size()];
        let first = &px[..3];
        let other = px.chunks(3).filter(|p| *p != first).count();
        assert!(other > 1000, "PNG is nearly flat: {other} pixels differ");
        let dark = px.chunks(3).filter(|p| p.iter().all(|&c| c < 80)).count();
        assert!(
            dark > 200,
            "PNG has hardly any text or axis: {dark} dark pixels"
        );
    }

    #[test]
    fn paths_go_through_task_node_rows_only() {
        // Task nodes 0..3; 3.. virtual.
        let pts = visit_points(&[0, 3, 4, 1, 1, 5, 2], 3);
        assert_eq!(pts, vec![(1.0, 1.0), (4.0, 2.0), (5.0, 2.0), (7.0, 3.0)]);
        assert!(visit_points(&[3, 4], 3).is_empty());
    }

    #[test]
    fn labels_are_left_out_where_they_overlap() {
        let placed = vec![[0, 0, 10, 10]];
        assert!(!fits(&placed, [5, 5, 15, 15]));
        assert!(fits(&placed, [10, 0, 20, 10]), "touching is no overlap");
        assert!(fits(&placed, [0, 11, 10, 20]));
    }

    #[test]
    fn timeline_arrivals_mark_late_visits() {
        let inst = tiny();
        // Node 0 (T = 60 s, c = 5 s): start, then back at step 14 (65 s later): late.
        let mut a = vec![0u32; 1];
        a.extend([3, 1]); // steps 2, 3: via virtual 3 to node 1
        a.extend(std::iter::repeat_n(1, 10)); // stays on node 1 to step 13
        a.push(0); // step 14 (the figure does not check moves)
        let plan = Plan::new(vec![a, vec![2; 14]]);
        let arr = arrivals(&inst, &plan);
        let at = |uav, step| arr.iter().find(|x| x.uav == uav && x.step == step).copied();
        assert_eq!(at(0, 1).map(|x| (x.node, x.late)), Some((0, false)));
        assert_eq!(at(0, 3).map(|x| (x.node, x.late)), Some((1, false)));
        assert_eq!(at(0, 14).map(|x| (x.node, x.late)), Some((0, true)));
        // A stay is one arrival; UAV 2 sits on node 2 all along.
        assert_eq!(arr.iter().filter(|x| x.uav == 0).count(), 3);
        assert_eq!(arr.iter().filter(|x| x.uav == 1).count(), 1);
    }

    #[test]
    fn every_figure_writes_svg_and_png() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("nested/folder");
        let inst = tiny();
        let plan = walk_plan(&inst);
        let eval = evaluate(&inst, &plan);

        let w = graph(&inst, "Tiny graph", &out.join("graph")).unwrap();
        assert_eq!(w.svg, out.join("graph.svg"));
        assert_eq!(w.png, out.join("graph.png"));
        check(&w, "Tiny graph");
        check(
            &paths(&inst, &plan, "Tiny paths", &out.join("paths")).unwrap(),
            "Tiny paths",
        );
        check(
            &periods(&inst, &eval, "Tiny periods", &out.join("periods")).unwrap(),
            "Tiny periods",
        );
        check(
            &timeline(&inst, &plan, "Tiny timeline", &out.join("timeline")).unwrap(),
            "Tiny timeline",
        );
        let series = vec![
            (
                "omaco".to_string(),
                vec![f64::INFINITY, 0.9, 0.5, 0.5, 0.43],
            ),
            ("aco".to_string(), vec![1.2, 1.0, 0.9, 0.85, 0.81]),
        ];
        check(
            &convergence(&series, "Tiny convergence", &out.join("conv")).unwrap(),
            "Tiny convergence",
        );
        let clouds = vec![
            (
                "a".to_string(),
                vec![(1.0, 2.0), (2.0, 3.0), (f64::NAN, 1.0)],
            ),
            ("b".to_string(), vec![(1.5, 1.0), (3.0, 2.5)]),
        ];
        check(
            &scatter(&clouds, "J1", "J2", "Tiny scatter", &out.join("scatter")).unwrap(),
            "Tiny scatter",
        );
        check(
            &lines(&clouds, "alpha", "J", "Tiny lines", &out.join("lines")).unwrap(),
            "Tiny lines",
        );
    }

    #[test]
    fn empty_inputs_draw_empty_charts() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        let inst = tiny();
        let empty = Plan::default();
        let eval = evaluate(&inst, &empty);
        check(
            &paths(&inst, &empty, "No plan", &out.join("p0")).unwrap(),
            "No plan",
        );
        check(
            &timeline(&inst, &empty, "No timeline", &out.join("t0")).unwrap(),
            "No timeline",
        );
        let short = Plan::new(vec![vec![0], vec![]]);
        check(
            &paths(&inst, &short, "One step", &out.join("p1")).unwrap(),
            "One step",
        );
        check(
            &periods(&inst, &eval, "No periods", &out.join("e0")).unwrap(),
            "No periods",
        );
        check(
            &convergence(&[], "Nothing", &out.join("c0")).unwrap(),
            "Nothing",
        );
        let inf = vec![("x".to_string(), vec![f64::INFINITY; 3])];
        check(
            &convergence(&inf, "All infinite", &out.join("c1")).unwrap(),
            "All infinite",
        );
        let one = vec![("x".to_string(), vec![0.5])];
        check(
            &convergence(&one, "One value", &out.join("c2")).unwrap(),
            "One value",
        );
        check(
            &scatter(&[], "x", "y", "No cloud", &out.join("s0")).unwrap(),
            "No cloud",
        );
        let flat = vec![("x".to_string(), vec![(2.0, 3.0), (2.0, 3.0)])];
        check(
            &lines(&flat, "x", "y", "One point", &out.join("l0")).unwrap(),
            "One point",
        );

        // One task node and no edge.
        let topo = Topology::new(
            vec![Node {
                id: "solo".into(),
                x: 5.0,
                y: 5.0,
            }],
            &[],
        )
        .unwrap();
        let g = Discretised::new(&topo, 40.0).unwrap();
        let solo = Instance::from_discretised(
            "solo",
            &g,
            vec!["solo".into()],
            vec![10.0],
            5.0,
            3,
            vec![0],
            CostSettings::default(),
        );
        let plan = Plan::new(vec![vec![0, 0, 0]]);
        let eval = evaluate(&solo, &plan);
        check(
            &graph(&solo, "Solo graph", &out.join("g1")).unwrap(),
            "Solo graph",
        );
        check(
            &paths(&solo, &plan, "Solo paths", &out.join("p2")).unwrap(),
            "Solo paths",
        );
        check(
            &periods(&solo, &eval, "Solo periods", &out.join("e1")).unwrap(),
            "Solo periods",
        );
    }

    #[test]
    fn a_bad_folder_is_an_io_error() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("file");
        std::fs::write(&file, b"x").unwrap();
        let err = convergence(&[], "t", &file.join("under")).unwrap_err();
        assert!(matches!(err, FigureError::Io { .. }), "{err}");
    }
}
