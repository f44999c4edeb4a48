"""``tension_stretch_gradient: spectral``: the source's stretch from the flow's exact gradient."""

import numpy as np

from vesiclecore.config import SimulationParameters
from vesiclecore.diagnostics import spectral_surface_divergence
from vesiclecore.io import load_state, parameters_from_attributes
from vesiclecore.model import VesicleModel
from vesiclecore.shape_measures import membrane_mesh, values_on_membrane
from vesiclecore.simulation import Simulation

#: a short shear run on a coarse grid, long enough for σ to answer the stretch (T γ ≈ 10³/τ_κ²)
SHEAR = dict(reduced_volume=0.9, capillary_number=1.0, interface_width=0.25, grid_points=24,
             width_to_spacing=1.0, fftw_planning="estimate", output_interval=0.05,
             snapshot_interval=0.1, end_time=0.1, initial_inclination=0.4,
             tension_source_weight="profile", tension_grid_damping=200.0)


def _final_state(tmp_path, **options):
    path = tmp_path / f"run_{'_'.join(map(str, options.values())) or 'stencil'}.nc"
    Simulation(SimulationParameters(**SHEAR, **options), path).run()
    dataset, phi, sigma, _u = load_state(path)
    parameters = parameters_from_attributes(dataset.attrs)
    model = VesicleModel(parameters, parameters.grid())
    model.rates(phi, sigma, np.zeros_like(phi), np.zeros_like(sigma))
    return parameters, model, phi, sigma


def _stencil_stretch(parameters, grid, phi, sigma):
    """The stencil's ∇_s·v of the same state (the same σ, so the same flow)."""
    stencil = VesicleModel(parameters.replace(tension_stretch_gradient="stencil"), grid)
    stencil.rates(phi, sigma, np.zeros_like(phi), np.zeros_like(sigma))
    return stencil.surface_divergence


def test_the_model_reads_the_spectral_stretch_when_asked(tmp_path):
    """With the option the model's ∇_s·v is the flow's exact one (the imposed shear included),
    which differs from the stencil's on the coarse grid."""
    parameters, model, phi, sigma = _final_state(tmp_path, tension_stretch_gradient="spectral")
    exact = spectral_surface_divergence(model.velocity, model.normal, parameters.shear_rate,
                                        model.grid)
    np.testing.assert_allclose(model.surface_divergence, exact, atol=1e-9 * np.abs(exact).max())
    stencil = _stencil_stretch(parameters, model.grid, phi, sigma)
    assert np.abs(stencil - model.surface_divergence).max() > 0.01 * np.abs(exact).max()


def test_the_spectral_source_holds_the_flows_own_stretch_on_the_membrane(tmp_path):
    """The same run with the source reading the stencil's stretch and the exact one: on φ = 0 the
    flow's exact stretch ends 2.5 times smaller with the exact source (0.15 against 0.38 at this
    coarse grid), while the stencil reads about the same (0.14–0.15) in both."""
    readings = {}
    for gradient in ("stencil", "spectral"):
        parameters, model, phi, sigma = _final_state(tmp_path, tension_stretch_gradient=gradient)
        h = model.grid.spacing
        vertices, _faces = membrane_mesh(phi, h)
        exact = spectral_surface_divergence(model.velocity, model.normal, parameters.shear_rate,
                                            model.grid)
        stencil = _stencil_stretch(parameters, model.grid, phi, sigma)
        readings[gradient] = {"exact": np.abs(values_on_membrane(exact, vertices, h)).max(),
                              "stencil": np.abs(values_on_membrane(stencil, vertices, h)).max()}
    assert readings["spectral"]["exact"] < 0.6 * readings["stencil"]["exact"], readings
    assert readings["spectral"]["stencil"] < 1.5 * readings["stencil"]["stencil"], readings
