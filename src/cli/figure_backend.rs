//! The figures' drawing backend: plotters' bitmap backend with the text laid out and drawn here.
//! plotters' own ab_glyph path places each glyph's outline at the pen position and drops its
//! left side bearing, so narrow glyphs stand apart ("last 1 00 cycles", issue 34); here every
//! glyph is drawn where its outline's pixel bounds say, after kerning and advance, with the same
//! bundled font (egui's Ubuntu-Light). Everything but text is the bitmap backend's.

use ab_glyph::{Font as _, FontRef, PxScale, ScaleFont as _};
use plotters::backend::BitMapBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// The figure font (egui's bundled Ubuntu-Light: no system font lookup).
fn font() -> Option<FontRef<'static>> {
    FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT).ok()
}

/// One glyph's coverage, as `(x, y, coverage)` from the text box's top-left corner.
type Ink = Vec<(i32, i32, f32)>;

/// Lays out `text` at `size_px` on one line: the box's width and height and the glyphs' ink, the
/// baseline at the font's ascent below the box's top.
pub fn layout_text(text: &str, size_px: f64) -> Option<((i32, i32), Ink)> {
    let font = font()?;
    let scale = PxScale::from(size_px as f32);
    let scaled = font.as_scaled(scale);
    let ascent = scaled.ascent();
    let height = (ascent - scaled.descent()).ceil() as i32;
    let mut caret = 0.0f32;
    let mut prev = None;
    let mut ink = Ink::new();
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            caret += scaled.kern(p, id);
        }
        prev = Some(id);
        let glyph = id.with_scale_and_position(scale, ab_glyph::point(caret, ascent));
        if let Some(outline) = font.outline_glyph(glyph) {
            let b = outline.px_bounds();
            let (x0, y0) = (b.min.x as i32, b.min.y as i32);
            outline.draw(|x, y, cov| ink.push((x0 + x as i32, y0 + y as i32, cov)));
        }
        caret += scaled.h_advance(id);
    }
    Some(((caret.ceil() as i32, height), ink))
}

/// plotters' bitmap backend with text from [`layout_text`].
pub struct FigureBackend<'a> {
    inner: BitMapBackend<'a>,
}

impl<'a> FigureBackend<'a> {
    /// A backend drawing into `rgb`, an RGB buffer of `size` pixels.
    pub fn with_buffer(rgb: &'a mut [u8], size: (u32, u32)) -> Self {
        Self {
            inner: BitMapBackend::with_buffer(rgb, size),
        }
    }
}

fn no_font<E: std::error::Error + Send + Sync>() -> DrawingErrorKind<E> {
    DrawingErrorKind::FontError(Box::new(std::io::Error::other(
        "the bundled figure font could not be read",
    )))
}

impl DrawingBackend for FigureBackend<'_> {
    type ErrorType = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let ((w, h), _) = layout_text(text, style.size()).ok_or_else(no_font)?;
        Ok((w.max(0) as u32, h.max(0) as u32))
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let ((w, h), ink) = layout_text(text, style.size()).ok_or_else(no_font)?;
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -w,
            HPos::Center => -w / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -h / 2,
            VPos::Bottom => -h,
        };
        let transform = style.transform();
        let (width, height) = self.get_size();
        for (x, y, coverage) in ink {
            let (x, y) = transform.transform(x + dx, y + dy);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && y >= 0 && x < width as i32 && y < height as i32 && coverage > 0.0 {
                let c = BackendColor {
                    alpha: color.alpha * f64::from(coverage.min(1.0)),
                    rgb: color.rgb,
                };
                self.inner.draw_pixel((x, y), c)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    /// The inked column runs of `ink` (glyphs that do not touch are separate runs).
    fn column_runs(ink: &Ink, width: i32) -> Vec<(i32, i32)> {
        let mut cols = vec![0.0f32; width.max(1) as usize + 1];
        for &(x, _, c) in ink {
            if (0..cols.len() as i32).contains(&x) {
                cols[x as usize] += c;
            }
        }
        let mut runs = Vec::new();
        let mut start = None;
        for (x, &c) in cols.iter().enumerate() {
            match (c > 0.3, start) {
                (true, None) => start = Some(x as i32),
                (false, Some(s)) => {
                    runs.push((s, x as i32 - 1));
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            runs.push((s, cols.len() as i32 - 1));
        }
        runs
    }

    #[test]
    fn digits_are_evenly_spaced_with_their_side_bearings() {
        // "100": the narrow 1 has a wide left side bearing; dropped, the gap after it grows
        // (plotters' "1 00").
        let ((w, h), ink) = layout_text("100", 20.0).expect("font");
        assert!(w > 20 && (18..=24).contains(&h), "box {w}×{h}");
        let runs = column_runs(&ink, w);
        assert_eq!(runs.len(), 3, "three glyphs: {runs:?}");
        let gap_10 = runs[1].0 - runs[0].1;
        let gap_00 = runs[2].0 - runs[1].1;
        assert!(
            (gap_10 - gap_00).abs() <= 2,
            "gaps 1→0 {gap_10} px and 0→0 {gap_00} px: {runs:?}"
        );
        // Every glyph inside its box.
        assert!(ink
            .iter()
            .all(|&(x, y, _)| (-1..=w).contains(&x) && (-1..=h).contains(&y)));
    }

    #[test]
    fn centred_text_is_centred_on_its_anchor() {
        let (w, h) = (120u32, 40u32);
        let mut rgb = vec![255u8; (w * h * 3) as usize];
        {
            let root = FigureBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            let style = TextStyle::from(("sans-serif", 20).into_font()).pos(
                plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Center,
                ),
            );
            root.draw(&Text::new("100 cycles", (60, 20), style))
                .expect("draw");
            root.present().expect("present");
        }
        let inked: Vec<(u32, u32)> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| rgb[((y * w + x) * 3) as usize] < 128)
            .collect();
        assert!(inked.len() > 50, "text drawn: {} pixels", inked.len());
        let (xmin, xmax) = inked
            .iter()
            .fold((w, 0), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let (ymin, ymax) = inked
            .iter()
            .fold((h, 0), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let cx = f64::from(xmin + xmax) / 2.0;
        let cy = f64::from(ymin + ymax) / 2.0;
        assert!((cx - 60.0).abs() <= 3.0, "x centre {cx}");
        assert!((cy - 20.0).abs() <= 4.0, "y centre {cy}");
    }
}
