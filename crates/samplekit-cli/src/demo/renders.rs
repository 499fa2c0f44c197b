//! The report's renders: the zone plate through every sampler and filter, error maps, PSNR.

use super::*;
use crate::error::CliError;

pub(super) fn write_gray(path: &Path, img: &image::Image, space: Space) -> Result<(), CliError> {
    let codes = image::encode(&img.data, Depth::Eight, 1, None, space, None);
    crate::imageio::write_png(path, img.width, img.height, 1, &codes, Depth::Eight)
}

pub(super) fn renders(
    dir: &Path,
    plan: &RenderPlan,
    seed: u64,
    page: &mut Page,
) -> Result<(), CliError> {
    let (t, pb) = step("renders", (plan.filters.len() * plan.samplers.len()) as u64);
    let (size, spp) = (plan.size, plan.spp);
    let scene = Scene::new(&plan.scene.name, &plan.scene.options, size)?;
    let mut table = String::from("<tr><th>sampler</th>");
    for f in &plan.filters {
        table += &format!("<th>PSNR {} (dB)</th>", f.name());
    }
    table += "</tr>";
    let mut figs = String::new();
    let mut out = Vec::new();
    let refs: Vec<(&Filter, image::Image)> = plan
        .filters
        .iter()
        .map(|f| {
            let (r, _) = render::reference(&scene, f, 1024, 1 << 32, &NEVER, &|_| {})?;
            Ok((f, r))
        })
        .collect::<Result<_, CliError>>()?;
    for choice in &plan.samplers {
        let info = sampler::sampler_info(&choice.name)?;
        table += &format!(
            "<tr><td style=\"text-align:left\">{}</td>",
            esc(&choice.label)
        );
        figs += &format!(
            "<h3>{}</h3><p>{}</p><div class=\"row\">",
            esc(&choice.label),
            esc(info.summary)
        );
        let mut psnrs = Vec::new();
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
            let mse = image::mse(&img, reference)?;
            let psnr = image::psnr(mse);
            let mut err = image::error_map(&img, reference)?;
            for v in &mut err.data {
                *v *= 4.0;
            }
            let base = format!("fig/render-{}-{}", slug(choice), f.name());
            write_gray(&dir.join(format!("{base}.png")), &img, Space::Linear)?;
            write_gray(&dir.join(format!("{base}-error.png")), &err, Space::Stored)?;
            table += &format!("<td>{psnr:.2}</td>");
            figs += &format!(
                "<figure style=\"width:200px\"><img src=\"{base}.png\" alt=\"{0} {1}\"><figcaption>{1}: {psnr:.2} dB</figcaption></figure><figure style=\"width:200px\"><img src=\"{base}-error.png\" alt=\"{0} {1} error\"><figcaption>|error| × 4</figcaption></figure>",
                esc(&choice.label),
                f.name()
            );
            psnrs.push((f.name().to_string(), json::num(psnr)));
            tick(&pb);
        }
        table += "</tr>";
        figs += "</div>";
        out.push((choice.label.clone(), json::object(psnrs)));
    }
    page.html += &format!(
        "<h2 id=\"renders\">The {scene} scene through each sampler</h2><p>{}×{} pixels, {spp} spp, seed {seed}, splat mode; PSNR against the exact filtered image (the same numbers as <code>samplekit render --scene {scene} --sampler S --filter F --spp {spp} --size {}x{} --seed {seed} --reference --json</code>).</p><table>{table}</table>{figs}",
        size[0], size[1], size[0], size[1], scene = esc(&plan.scene.label)
    );
    done(pb);
    page.json.push(("render_psnr".into(), json::object(out)));
    page.times
        .push(("renders".into(), t.elapsed().as_secs_f64()));
    Ok(())
}
