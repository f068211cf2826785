# The elastocapillary regime map (issue 8 item 4; docs/regime-map.md):
#   snakemake --profile workflow/profiles/default --configfile config/regime.yaml                       # study `regime`
#   snakemake --profile workflow/profiles/slurm   --configfile config/regime.yaml                       # on a cluster
#   snakemake --profile workflow/profiles/default --configfile config/regime.yaml --config "run=[regime_small]"  # coarse, minutes
#   snakemake --profile workflow/profiles/default --configfile config/regime.yaml --config "run=[regime_coarse]" # docs/regime-map.md
#   snakemake --profile workflow/profiles/default --configfile config/regime.yaml --config "run=[regime_corner]" # the thin-layer corner, 69 min
#   snakemake --profile workflow/profiles/default --configfile config/regime.yaml --config "run=[regime_corner_thin]" # its H/R = 0.05 half resolved, 59 min
# This file replaces config/config.yaml (it is not merged into it). Keys: config/README.md.
#
# R/ℓ is swept through G at a fixed droplet: V = 0.85738 µm³ is the rigid cap of base radius
# R = 1 µm at SG186's Young angle (53.43°, the same for both tension sets), so the relative r_x
# grids are factors of R and G = (R/ℓ)·γ_al/R = 18.8 kPa × R/ℓ for the hybrid tensions (γ_al =
# 18.8 mN/m); the Neumann set ϑ_s = 40° has γ_al = 18.3195 mN/m, i.e. R/ℓ 2.6 % larger at the same
# G (the dataset's R_over_ell holds the exact value per case). 25 G values, 4 per decade, give
# R/ℓ = 1e-3 … 1e3. The droplet sinks and its contact line moves inwards as R/ℓ falls, so the
# r_x grid follows the optimum r_x* found on coarse meshes (0.56 R at R/ℓ = 1e-3, Neumann set;
# 0.68–0.72 R at 0.1; 0.89 R at 1; 0.98 R at 10): one block per range. The pinned-contact-line
# check refuses r_x/ℓ < 5e-4 (softdrop.core.materials.R_OVER_ELL_RANGE), hence no factor below 0.5 at
# R/ℓ = 1e-3. The hybrid droplet (ϑ_s = 0) is engulfed as R/ℓ → 0 and its energy keeps falling
# towards r_x → 0: for R/ℓ ≤ 0.01 its fit is `outside_grid` on purpose (docs/regime-map.md).
# Every case meshes for its own ℓ (`--lambda-c`, mesh stem `_lc<ℓ>`; tests/test_mesh_length.py).
# Units: µm, µm³, kPa, mN/m, degree, s.
results: results
resolution: default
run: [regime]
solver:
  max_steps: 400
  max_wall: 1800              # s per relaxation
fit:
  degree: 4                   # the paper's quartic
  min_points: 5
curves:
  points: 201
  grading: 2.0
studies:
  regime:
    title: "Regime map: SG186 hybrid (ϑs = 0) and Neumann ϑs = 40° droplets, R/ℓ = 1e-3 … 1e3 (H/R = 5) and H/R = 0.05 … 20"
    description: >
      Droplets of V = 0.85738 µm³ (rigid-cap base radius R = 1 µm at the Young angle 53.43°) with the
      SG186 hybrid tensions and the Neumann construction at ϑs = 40°, on substrates of shear modulus
      G = 0.0188 … 18800 kPa (R/ℓ = 1e-3 … 1e3, ℓ = γ_al/G), H = 5 µm; an H/R sweep 0.05, 0.3, 1, 5, 20
      at R/ℓ = 0.1, 0.32 and 1. Each case optimised over r_x (quartic fit of the physical energy).
    substrate: [SG186]
    volume: [0.85738]
    theta_s: [0.0, 40.0]
    # each relaxation starts from the converged one at the same r_x of the nearest larger G
    # (softdrop relax --warm-start): a droplet that sinks by its radius creeps from the flat start
    continuation: G
    blocks:
      # R/ℓ = 1e-3 … 0.1: the droplet sinks by about R, r_x* ≈ 0.55–0.72 R
      - H: [5.0]
        G: [0.0188, 0.0334317, 0.0594508, 0.10572, 0.188, 0.334317, 0.594508, 1.0572, 1.88]
        rx: {relative: [0.5, 0.56, 0.62, 0.68, 0.74, 0.8]}
      # R/ℓ = 0.18 … 1.8
      - H: [5.0]
        G: [3.34317, 5.94508, 10.572, 18.8, 33.4317]
        rx: {relative: [0.62, 0.69, 0.76, 0.83, 0.9, 0.97]}
      # R/ℓ = 3.2 … 18
      - H: [5.0]
        G: [59.4508, 105.72, 188.0, 334.317]
        rx: {relative: [0.84, 0.88, 0.92, 0.96, 1.0, 1.04]}
      # R/ℓ = 32 … 1000: nearly rigid
      - H: [5.0]
        G: [594.508, 1057.2, 1880.0, 3343.17, 5945.08, 10572.0, 18800.0]
        rx: {relative: [0.92, 0.95, 0.98, 1.01, 1.04, 1.07]}
      # H/R panel at R/ℓ = 0.1, 0.32 and 1 (H/R = 5 is in the blocks above); the soft thin-layer corner
      # R/ℓ ≤ 1e-2, H/R ≤ 0.3 needs the continuation far down in G and is study regime_corner below. The optimum
      # r_x* at R/ℓ = 0.1 is 0.50–0.53 R on H/R = 0.3, 0.58–0.62 R on 1 and 0.70–0.73 R on 20, but
      # 0.82 R and more on the thin H/R = 0.05, where the layer keeps the droplet nearly rigid: the
      # thin layer gets the R/ℓ = 1 grid at both R/ℓ. Every r_x of R/ℓ = 0.1 is also relaxed at
      # R/ℓ = 1 (the extra 0.4–0.54 R there widen that fit), with one outer radius L = 3 × 1.03 R,
      # so that the continuation starts every R/ℓ = 0.1 relaxation from R/ℓ = 1: from the far
      # field, r_x = 0.4–0.54 R took up to 400 Newton iterations (docs/numerics.md). R/ℓ = 0.32
      # (G = 5.94508 kPa, the H/R = 5 sequence's value) halves the continuation's tenfold step
      # 1 -> 0.1, which took up to 130 Newton iterations (docs/numerics.md, "Continuation in G")
      - H: [0.05]
        G: [1.88, 5.94508, 18.8]
        L: 3.09
        rx: {relative: [0.61, 0.68, 0.75, 0.82, 0.89, 0.96, 1.03]}
      - H: [0.3, 1.0, 20.0]
        G: [5.94508, 18.8]
        L: 3.09
        rx: {relative: [0.4, 0.47, 0.54, 0.61, 0.68, 0.75, 0.82, 0.89, 0.96, 1.03]}
      - H: [0.3, 1.0, 20.0]
        G: [1.88]
        L: 3.09
        rx: {relative: [0.4, 0.47, 0.54, 0.61, 0.68, 0.75, 0.82]}
    figures: [regime, energy_rx]
  regime_corner:
    title: "The soft thin-layer corner: SG186 hybrid and Neumann ϑs = 40° droplets, R/ℓ = 3.2e-3 … 1 on H/R = 0.05 and 0.3, with the orientation barrier"
    description: >
      The droplets of study regime on thin layers, H = 0.05 and 0.3 µm, down the continuation in G
      from R/ℓ = 1 to R/ℓ = 3.2e-3 (G = 18.8 … 0.0594508 kPa), each case optimised over r_x. From the
      far field this corner creeps to max_steps (or, without the orientation barrier, folds); here
      every relaxation starts from the converged one at the nearest larger G (docs/regime-map.md,
      "The soft thin-layer corner": H/R = 0.3 converges everywhere, H/R = 0.05 not below
      R/ℓ = 0.018 on its lower r_x). Below R/ℓ ≈ 1.3e-3 the liquid pressure exceeds the substrate's bulk modulus
      K = 1000 G on these layers, and the layer is crushed.
    substrate: [SG186]
    volume: [0.85738]
    theta_s: [0.0, 40.0]
    continuation: G
    blocks:
      # r_x* = 0.50–0.53 R on H/R = 0.3 at R/ℓ = 0.1 (study regime), r_x* ≥ 0.82 R on the thin
      # H/R = 0.05; below R/ℓ = 0.03 the energy on both layers rises with r_x from 0.4 R and 0.7 R
      # (first run of this study), and on H/R = 0.3 r_x* falls to 0.31 R at R/ℓ = 0.032 and below
      # 0.28 R further down (the run at e3529a8), hence the grids' lower points
      - H: [0.3]
        G: [18.8, 5.94508, 1.88, 1.0572, 0.594508, 0.334317, 0.188, 0.10572, 0.0594508]
        rx: {relative: [0.16, 0.22, 0.28, 0.34, 0.4, 0.46, 0.52, 0.58, 0.64, 0.7]}
      - H: [0.05]
        G: [18.8, 5.94508, 1.88, 1.0572, 0.594508, 0.334317, 0.188, 0.10572, 0.0594508]
        rx: {relative: [0.46, 0.52, 0.58, 0.64, 0.7, 0.76, 0.82, 0.88, 0.94, 1.0]}
    figures: [regime, energy_rx]
  regime_corner_thin:
    title: "The thin layer's corner resolved: SG186 hybrid and Neumann ϑs = 40° droplets on H/R = 0.05, R/ℓ = 3.2e-3 … 1, r_x down to 0.3 R, up to 2000 steps"
    description: >
      The H/R = 0.05 half of study regime_corner with what its fits lacked (docs/numerics.md, "The
      corner's max_steps failures creep to convergence"): below R/ℓ = 0.018 the optimum lies at or
      below 0.5 R, under that study's grid, and its slowest relaxations creep for 445–1825 Newton
      iterations, beyond its cap of 400. Here the r_x grid reaches 0.3 R (0.04 R apart below 0.46 R)
      and the cap is 2000 steps; the rest as in regime_corner (the same L = 3 R, so the energies
      compare, and the continuation in G).
    substrate: [SG186]
    volume: [0.85738]
    theta_s: [0.0, 40.0]
    continuation: G
    max_steps: 2000
    blocks:
      - H: [0.05]
        G: [18.8, 5.94508, 1.88, 1.0572, 0.594508, 0.334317, 0.188, 0.10572, 0.0594508]
        rx: {relative: [0.3, 0.34, 0.38, 0.42, 0.46, 0.52, 0.58, 0.64, 0.7, 0.76, 0.82, 0.88, 0.94, 1.0]}
    figures: [regime, energy_rx]
  regime_corner_small:
    title: "The soft thin-layer corner, small and coarse: SG186 hybrid droplet on H/R = 0.3, R/ℓ = 0.1 and 0.032"
    description: >
      The test version of study regime_corner (tests/workflow/test_workflow_regime.py): coarse meshes,
      the hybrid set only, one step of its continuation in G (R/ℓ = 0.1 -> 0.032, a quarter decade
      skipped) on the H/R = 0.3 layer, with six r_x around the optima of both G.
    resolution: coarse
    substrate: [SG186]
    volume: [0.85738]
    theta_s: [0.0]
    continuation: G
    blocks:
      - H: [0.3]
        G: [1.88, 0.594508]
        rx: {relative: [0.28, 0.34, 0.4, 0.46, 0.52, 0.58]}
    figures: [regime]
  regime_small:
    title: "Regime map, small and coarse: Neumann ϑs = 40°, R/ℓ = 1e-3 and 10, H/R = 5 and 1"
    description: >
      The development and test version of study regime (tests/workflow/test_workflow_regime.py):
      coarse meshes, the Neumann set only, a liquid-like (R/ℓ = 1e-3) and a stiff (R/ℓ = 10)
      droplet on H = 5 µm and the stiff one also on H = 1 µm.
    resolution: coarse
    substrate: [SG186]
    volume: [0.85738]
    theta_s: [40.0]
    blocks:
      - {H: [5.0], G: [0.0188], rx: {relative: [0.5, 0.55, 0.6, 0.65, 0.7]}}
      - {H: [1.0, 5.0], G: [188.0], rx: {relative: [0.88, 0.93, 0.98, 1.03, 1.08]}}
    figures: [regime]
  regime_coarse:
    title: "Regime map at coarse resolution: 13 R/ℓ = 1e-3 … 1e3 per tension set (H/R = 5), H/R = 0.05 … 20 at R/ℓ = 1"
    description: >
      The map of docs/regime-map.md as measured on the shared development machine: study regime with every
      second R/ℓ (two per decade), five r_x per case over the same ranges, the H/R series at R/ℓ = 1 only,
      coarse meshes.
    resolution: coarse
    substrate: [SG186]
    volume: [0.85738]
    theta_s: [0.0, 40.0]
    blocks:
      - {H: [5.0], G: [0.0188, 0.0594508, 0.188, 0.594508, 1.88], rx: {relative: [0.5, 0.575, 0.65, 0.725, 0.8]}}
      - {H: [5.0], G: [5.94508, 18.8], rx: {relative: [0.62, 0.7, 0.78, 0.86, 0.94]}}
      - {H: [5.0], G: [59.4508, 188.0], rx: {relative: [0.84, 0.89, 0.94, 0.99, 1.04]}}
      - {H: [5.0], G: [594.508, 1880.0, 5945.08, 18800.0], rx: {relative: [0.92, 0.955, 0.99, 1.025, 1.06]}}
      - {H: [0.05, 1.0, 20.0], G: [18.8], rx: {relative: [0.7, 0.78, 0.86, 0.94, 1.02]}}
    figures: [regime]
