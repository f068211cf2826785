# Default study: what `snakemake --profile workflow/profiles/default` builds (coarse meshes,
# a few minutes on 2 cores). Every key is documented in config/README.md; units: µm, µm³,
# kPa, mN/m, degree, s.
results: results
resolution: coarse
solver:
  energy: null            # the solver's default substrate energy
  max_wall: 600           # s per relaxation: an honest "not converged" instead of a hang
fit:
  degree: 4
  min_points: 5
studies:
  default:
    title: "SG186, V = 0.85 and 0.042 µm³, G and G/4: energy minimum over r_x (coarse mesh)"
    description: >
      The paper's energy-minimum procedure for the two smaller SG186 comparison droplets
      (R ≈ 1 µm and 0.34 µm) with the fitted shear modulus G = 224 kPa and with G/4: stationary
      states for 7 initial radii r_x in ±15 % of the rigid-cap base radius, quartic fit of the
      stationary energy, optimised shape at r_x*.
    substrate: [SG186]
    volume: [0.85, 0.042]
    rx: {span: 0.15, points: 7}
    G: {relative: [1.0, 0.25]}
    H: [7.0]
    theta_s: [0.0]
    figures: [energy_rx, shapes_rx, droplets, compare_G, stretch]
