//! The report's renders: the zone plate through every sampler and filter, error maps, PSNR.

use super::*;
use crate::error::CliError;

pub(super) fn write_gray(path: &Path, img: &image::Image, space: Space) -> Result<(), CliError> {
    let codes = image::encode(&img.data, Depth::Eight, 1, None, space, None);
    crate::imageio::write_png(path, img.width, img.height, 1, &codes, Depth::Eight)
}

/// An image at its own size (1×), linking to its file.
pub(super) fn true_size_img(src: &str, width: u32, height: u32, alt: &str) -> String {
    scaled_img(src, width, height, 1, alt)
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
    let mut table = String::from("<table class=\"sortable\"><tr><th class=\"l\">sampler</th>");
    for f in &plan.filters {
        table += &format!("<th>PSNR {} (dB)</th>", f.name());
    }
    table += "</tr>";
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
    let mut all: Vec<f64> = done_renders
        .iter()
        .flat_map(|(_, _, row)| {
            row.iter()
                .flat_map(|r| r.2.data.iter().map(|&v| f64::from(v)))
        })
        .filter(|v| v.is_finite())
        .collect();
    all.sort_by(f64::total_cmp);
    let top = all
        .get(all.len() * 995 / 1000)
        .copied()
        .filter(|v| *v > 0.0)
        .map_or(1.0, crate::figure::nice_step);
    let bar = ColourBar {
        label: "|error|".into(),
        lo: 0.0,
        hi: top,
        log: false,
        ramp: Ramp::Colour,
    };
    let mut figs = String::new();
    for (choice, info, row) in &done_renders {
        table += &format!("<tr><td class=\"l\">{}</td>", esc(&choice.label));
        figs += &format!(
            "<h3>{}</h3><p>{}</p><div class=\"row\">",
            esc(&choice.label),
            esc(info.summary)
        );
        let mut psnrs = Vec::new();
        for (k, (f, img, err, psnr)) in row.iter().enumerate() {
            let base = format!("fig/render-{}-{}", slug(choice), f.name());
            write_gray(&dir.join(format!("{base}.png")), img, Space::Linear)?;
            crate::figure::raster(
                &dir.join(format!("{base}-error.png")),
                &err.data,
                err.width as usize,
                err.height as usize,
                0.0,
                top,
                false,
                Ramp::Colour,
            )?;
            table += &format!("<td>{psnr:.2}</td>");
            if k == 0 {
                figs += &format!(
                    "<figure>{}<figcaption>{}, {}: {psnr:.2} dB</figcaption></figure>",
                    true_size_img(
                        &format!("{base}.png"),
                        img.width,
                        img.height,
                        &format!("{} {}", choice.label, f.name())
                    ),
                    esc(&choice.label),
                    f.name()
                );
            }
            figs += &format!(
                "<figure>{}<figcaption>|error|, {}: {psnr:.2} dB (<a href=\"{base}.png\">image</a>)</figcaption></figure>",
                true_size_img(&format!("{base}-error.png"), err.width, err.height, &format!("{} {} error", choice.label, f.name())),
                f.name()
            );
            psnrs.push((f.name().to_string(), json::num(*psnr)));
        }
        figs += &crate::figure::colour_bar_svg(&bar, size[1] as f64);
        table += "</tr>";
        figs += "</div>";
        out.push((choice.label.clone(), json::object(psnrs)));
    }
    table += "</table>";
    page.html += &format!(
        "<h2 id=\"renders\">The {scene} scene through each sampler</h2><p class=\"note\">{}×{} pixels, {spp} spp, seed {seed}, splat mode; PSNR against the exact filtered image (the same numbers as <code>samplekit render --scene {scene} --sampler S --filter F --spp {spp} --size {}x{} --seed {seed} --reference --json</code>). Each row shows the first filter's image and every filter's absolute error against its reference, all on one colour scale (0 to {top}), at one pixel per pixel.</p>{table}{figs}",
        size[0], size[1], size[0], size[1], scene = esc(&plan.scene.label)
    );
    done(pb);
    page.json.push(("render_psnr".into(), json::object(out)));
    page.times
        .push(("renders".into(), t.elapsed().as_secs_f64()));
    Ok(())
}
