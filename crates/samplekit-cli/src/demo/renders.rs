//! The report's renders: the zone plate through every sampler and filter, error maps, PSNR.

use super::*;
use crate::error::CliError;

pub(super) fn write_gray(path: &Path, img: &image::Image, space: Space) -> Result<(), CliError> {
    let codes = image::encode(&img.data, Depth::Eight, 1, None, space, None);
    crate::imageio::write_png(path, img.width, img.height, 1, &codes, Depth::Eight)
}

/// An image at `scale`× its size (whole pixels, not resampled), linking to its file.
pub(super) fn scaled_img(src: &str, width: u32, height: u32, scale: u32, alt: &str) -> String {
    format!(
        "<a href=\"{src}\"><img class=\"px\" src=\"{src}\" width=\"{}\" height=\"{}\" alt=\"{}\"></a>",
        width * scale,
        height * scale,
        esc(alt)
    )
}

/// A render as `{base}.png` (grey, linear) and its error map as `{base}-error.png` (the colour
/// ramp over 0..=`top`), under `dir`.
fn write_render(
    dir: &Path,
    base: &str,
    img: &image::Image,
    err: &image::Image,
    top: f64,
) -> Result<(), CliError> {
    write_gray(&dir.join(format!("{base}.png")), img, Space::Linear)?;
    crate::figure::raster(
        &dir.join(format!("{base}-error.png")),
        &err.data,
        err.width as usize,
        err.height as usize,
        0.0,
        top,
        false,
        crate::figure::Ramp::Colour,
    )
}

/// The report's renders: the plan's scene through every sampler and filter of the render plan
/// at its size and spp, against a 1024-spp reference per filter; the images, their error maps
/// on one shared colour scale and the PSNR of each.
pub(super) fn renders(
    dir: &Path,
    plan: &RenderPlan,
    seed: u64,
    page: &mut Page,
) -> Result<(), CliError> {
    use crate::figure::{ColourBar, Ramp};
    let (t, pb) = step("renders", (plan.filters.len() * plan.samplers.len()) as u64);
    let (size, spp) = (plan.size, plan.spp);
    let scene = Scene::new(&plan.scene.name, &plan.scene.options, size)?;
    let mut out = Vec::new();
    let refs: Vec<(&Filter, image::Image)> = plan
        .filters
        .iter()
        .map(|f| {
            let (r, _) = render::reference(&scene, f, 1024, 1 << 32, &NEVER, &|_| {})?;
            Ok((f, r))
        })
        .collect::<Result<_, CliError>>()?;
    // every render and its error first: the error maps share one colour scale
    let mut done_renders = Vec::new();
    for choice in &plan.samplers {
        let info = sampler::sampler_info(&choice.name)?;
        let mut row = Vec::new();
        for (f, reference) in &refs {
            let s = Settings {
                size,
                spp,
                sampler: info.name.into(),
                sampler_options: choice.options.clone(),
                seed,
                filter: (*f).clone(),
                mode: Mode::Splat,
                memory_limit: 1 << 32,
            };
            let film = render::film(&s)?;
            let img = render::render(&film, &scene, &NEVER, &|_| {})?;
            let psnr = image::psnr(image::mse(&img, reference)?);
            let err = image::error_map(&img, reference)?;
            row.push((*f, img, err, psnr));
            tick(&pb);
        }
        done_renders.push((choice, info, row));
    }
    let top = error_scale(
        done_renders
            .iter()
            .flat_map(|(_, _, row)| row.iter().map(|r| &r.2)),
    );
    let bar = ColourBar {
        label: "|error|".into(),
        lo: 0.0,
        hi: top,
        log: false,
        ramp: Ramp::Colour,
    };
    let mut rows = Vec::new();
    for (choice, info, row) in &done_renders {
        let mut psnrs = Vec::new();
        let mut cells = Vec::new();
        for (f, img, err, psnr) in row {
            let base = format!("fig/render-{}-{}", slug(choice), f.name());
            write_render(dir, &base, img, err, top)?;
            cells.push(minijinja::context! {
                filter => f.name(),
                psnr => format!("{psnr:.2}"),
                image => format!("{base}.png"),
                error => format!("{base}-error.png"),
            });
            psnrs.push((f.name().to_string(), json::num(*psnr)));
        }
        rows.push(minijinja::context! {
            label => &choice.label,
            summary => info.summary,
            cells => cells,
        });
        out.push((choice.label.clone(), json::object(psnrs)));
    }
    page.html += &crate::templates::render(
        "renders.html",
        minijinja::context! {
            scene => &plan.scene.label,
            w => size[0],
            h => size[1],
            spp => spp,
            seed => seed,
            top => top,
            filters => plan.filters.iter().map(|f| f.name()).collect::<Vec<_>>(),
            rows => rows,
            bar => crate::figure::colour_bar_svg(&bar, size[1] as f64),
        },
    )?;
    done(pb);
    page.json.push(("render_psnr".into(), json::object(out)));
    page.times
        .push(("renders".into(), t.elapsed().as_secs_f64()));
    Ok(())
}

/// The top of the error maps' shared colour scale: the 99.5th percentile of every finite
/// error, rounded up to 1, 2 or 5 × 10ᵏ (1 when there is none above 0).
fn error_scale<'a>(maps: impl Iterator<Item = &'a image::Image>) -> f64 {
    let mut all: Vec<f64> = maps
        .flat_map(|m| m.data.iter().map(|&v| f64::from(v)))
        .filter(|v| v.is_finite())
        .collect();
    all.sort_by(f64::total_cmp);
    all.get(all.len() * 995 / 1000)
        .copied()
        .filter(|v| *v > 0.0)
        .map_or(1.0, crate::figure::nice_step)
}

/// The samples per pixel of the report's Cornell box renders.
const CORNELL_SPP: [u32; 3] = [4, 16, 64];

/// A linear RGB image as an 8-bit PNG at `fig/{name}.png` under `dir`; its path there.
fn write_rgb(dir: &Path, name: &str, img: &image::Image) -> Result<String, CliError> {
    let codes = image::encode(&img.data, Depth::Eight, 3, None, Space::Linear, None);
    let path = format!("fig/{name}.png");
    crate::imageio::write_png(
        &dir.join(&path),
        img.width,
        img.height,
        3,
        &codes,
        Depth::Eight,
    )?;
    Ok(path)
}

/// The Cornell box's RMSE against the reference with `choice` at each of [`CORNELL_SPP`]
/// (box filter, splatted), and the render at the last.
fn cornell_rmse(
    choice: &Choice,
    seed: u64,
    reference: &image::Image,
) -> Result<(Vec<f64>, Option<image::Image>), CliError> {
    let info = sampler::sampler_info(&choice.name)?;
    let mut rmse = Vec::new();
    let mut last = None;
    for spp in CORNELL_SPP {
        let s = Settings {
            size: samplekit::scene::cornell::REFERENCE_SIZE,
            spp,
            sampler: info.name.into(),
            sampler_options: choice.options.clone(),
            seed,
            filter: Filter::new("box", &Options::new())?,
            mode: Mode::Splat,
            memory_limit: 1 << 32,
        };
        let img = render::render_cornell(&s, &NEVER, &|_| {})?;
        rmse.push(image::mse(&img, reference)?.sqrt());
        last = Some(img);
    }
    Ok((rmse, last))
}

/// The report's path-traced Cornell box: every sampler of the render plan at 4, 16 and 64 spp
/// (64×64, box filter, against the shipped reference), its RMSE and log-log slope, the
/// 64-spp images and the chart of RMSE against spp.
pub(super) fn cornell(
    dir: &Path,
    plan: &RenderPlan,
    seed: u64,
    page: &mut Page,
) -> Result<(), CliError> {
    use samplekit::scene::cornell;
    let (t, pb) = step("cornell", plan.samplers.len() as u64);
    let size = cornell::REFERENCE_SIZE;
    let reference = cornell::reference()?;
    let scale = 3;
    let mut rows = Vec::new();
    let mut series = Vec::new();
    let mut out = Vec::new();
    for choice in &plan.samplers {
        let (rmse, last) = cornell_rmse(choice, seed, &reference)?;
        let logs: Vec<f64> = CORNELL_SPP.iter().map(|&n| (n as f64).ln()).collect();
        let ln_rmse: Vec<f64> = rmse.iter().map(|e| e.ln()).collect();
        let slope = samplekit::math::fit::fit_line(&logs, &ln_rmse).0;
        let image = match last {
            Some(img) => write_rgb(dir, &format!("cornell-{}", slug(choice)), &img)?,
            None => String::new(),
        };
        series.push(Series {
            name: format!("{} ({})", choice.label, super::gallery::signed(slope)),
            points: CORNELL_SPP
                .iter()
                .map(|&n| n as f64)
                .zip(rmse.iter().copied())
                .collect(),
        });
        rows.push(minijinja::context! {
            label => &choice.label,
            rmse => rmse.iter().map(|e| format!("{e:.4}")).collect::<Vec<_>>(),
            slope => super::gallery::signed(slope),
            image => image,
        });
        out.push((
            choice.label.clone(),
            json::obj(vec![
                (
                    "rmse",
                    Json::Array(rmse.iter().map(|&e| json::num(e)).collect()),
                ),
                ("slope", json::num(slope)),
            ]),
        ));
        tick(&pb);
    }
    let reference_image = write_rgb(dir, "cornell-reference", &reference)?;
    let chart = super::gallery::convergence_chart_over(
        "Cornell box: RMSE against spp",
        "samples per pixel",
        "RMSE",
        series,
    );
    page.html += &crate::templates::render(
        "cornell.html",
        minijinja::context! {
            w => size[0],
            h => size[1],
            sw => size[0] * scale,
            sh => size[1] * scale,
            spps => CORNELL_SPP,
            last => CORNELL_SPP[CORNELL_SPP.len() - 1],
            seed => seed,
            depth => cornell::MAX_DEPTH,
            reference_spp => cornell::REFERENCE_SPP,
            reference_se => format!("{:.1e}", cornell::REFERENCE_STANDARD_ERROR),
            reference => reference_image,
            chart => chart.svg(false),
            rows => rows,
        },
    )?;
    done(pb);
    page.json.push(("cornell_rmse".into(), json::object(out)));
    page.times
        .push(("cornell".into(), t.elapsed().as_secs_f64()));
    Ok(())
}
