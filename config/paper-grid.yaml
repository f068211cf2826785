# Grid-mode reference for the optimum search (issue 12; docs/reproduction.md §11):
#   snakemake --profile workflow/profiles/default --configfile config/paper-grid.yaml
# The studies of config/paper.yaml that use `optimum: search`, here on their r_x grids (the paper's
# 7-point ±15 % grids, the wider grids for G/16 and the 13 nm lens), on the same meshes as the
# search (per-ℓ meshes). `benchmarks/optimum_search.py --results <search run> --reference <this run>`
# compares r_x* and the optimum energies case by case (`--reference-alias intro=lens_narrow
# shear_modulus=shear_modulus_narrow`). `lens_narrow` is the 13 nm lens again on a
# 7-point grid of spacing 0.03 r_cap around its optimum (≈ 0.74 r_cap): the paper's 8-point grid of
# spacing 0.1 r_cap leaves its quartic with a residual of 2e-3 of the energy range.
# This file replaces config/config.yaml (it is not merged into it). Keys: config/README.md.
results: results
resolution: default
solver:
  max_wall: 7200              # s per relaxation
fit:
  degree: 4
  min_points: 5
curves:
  points: 801
  grading: 2.0
studies:
  thickness:
    title: "Dependence on the substrate thickness H = 5, 7, 10 µm (SG186, V = 15.1 µm³)"
    description: >
      Appendix "Dependence on Substrate Thickness": the largest SG186 droplet (R ≈ 2.7 µm,
      comparable to H) on substrates of thickness 5, 7 and 10 µm.
    substrate: [SG186]
    volume: [15.1]
    rx: {span: 0.15, points: 7}
    H: [5.0, 7.0, 10.0]
    figures: [compare_H, energy_rx]
  solid_angle:
    title: "Same Young angle, solid opening angle 0° vs 40° (SG186, R ≈ 2 µm)"
    description: >
      Appendix "Dependence on Solid Angle": V = 6.86 µm³ (the rigid cap of base radius 2 µm at
      SG186's Young angle 53.43°); ϑ_s = 0 uses the hybrid tensions, ϑ_s = 40° the Neumann
      triangle at the same Young angle and γ_as.
    substrate: [SG186]
    volume: [6.86]
    rx: {span: 0.15, points: 7}
    theta_s: [0.0, 40.0]
    figures: [compare_theta_s, energy_rx]
  shear_modulus:
    title: "G = G_SG186 vs G_SG186/16 (SG186, V = 15.1 µm³)"
    description: >
      Appendix "Dependence on PDMS Shear Modulus": the largest SG186 droplet with the fitted
      G = 224 kPa and with G/16 = 14 kPa.
    substrate: [SG186]
    volume: [15.1]
    # the G/16 droplet sinks in: its optimum lies below 0.85 of the rigid-cap radius
    rx: {relative: [0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15]}
    G: {relative: [1.0, 0.0625]}
    max_steps: 1000
    figures: [compare_G, energy_rx]
  sg184_modulus:
    title: "SG184: fitted G = 298 kPa vs measured G = 595 kPa (V = 20.8 µm³)"
    description: >
      Main text: the SG184 modulus fitted to the depression of the largest droplet is half the
      rheometer value. The largest SG184 droplet with both moduli, each optimised over r_x, shows
      how much its indentation changes.
    substrate: [SG184]
    volume: [20.8]
    rx: {span: 0.15, points: 7}
    G: [298.0, 595.0]
    figures: [compare_G, energy_rx]
  stretch:
    title: "Local stretch near the contact line, SG186, R ≈ 1 µm (V = 0.85 µm³)"
    description: >
      Appendix "Magnitude of displacement near TPCL": sqrt(tr(FᵀF)/3) around the contact line of
      the optimised R ≈ 1 µm SG186 droplet; ParaView fields are written too.
    substrate: [SG186]
    volume: [0.85]
    rx: {span: 0.15, points: 7}
    fields: true
    figures: [stretch, energy_rx]
  intro:
    title: "Introductory droplets on SG186: R ≈ 2.5 µm, 300 nm, 13 nm (H = 7 µm)"
    description: >
      Figure of the introduction: volumes of rigid caps with base radius 2.5 µm, 0.3 µm and
      0.013 µm at SG186's Young angle (13.4, 0.0231, 1.88e-6 µm³).
    substrate: [SG186]
    blocks:
      - {volume: [13.4, 0.0231], rx: {span: 0.15, points: 7}}
      # R ≈ 13 nm ≪ λ_c = 80 nm: a liquid lens that sinks in, far below the rigid-cap radius
      - {volume: [1.88e-6], rx: {relative: [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]}}
    max_steps: 1000
    figures: [intro, energy_rx]
  lens_narrow:
    title: "The 13 nm lens of the introduction on a narrow r_x grid (SG186, V = 1.88e-6 µm³)"
    description: >
      Reference for the search: 7 initial radii 0.65–0.83 r_cap around the optimum.
    substrate: [SG186]
    volume: [1.88e-6]
    rx: {relative: [0.65, 0.68, 0.71, 0.74, 0.77, 0.80, 0.83]}
    max_steps: 1000
    figures: [energy_rx]
  shear_modulus_narrow:
    title: "The G/16 droplet on a narrow r_x grid (SG186, V = 15.1 µm³, G = 14 kPa)"
    description: >
      Reference for the search: 7 initial radii 0.90–0.96 r_cap around the optimum (≈ 0.931 r_cap); the
      10-point grid of shear_modulus (0.70–1.15 r_cap) leaves its quartic with a residual of 1.2e-3 of the range.
    substrate: [SG186]
    volume: [15.1]
    G: {relative: [0.0625]}
    rx: {relative: [0.90, 0.91, 0.92, 0.93, 0.94, 0.95, 0.96]}
    max_steps: 1000
    figures: [energy_rx]
