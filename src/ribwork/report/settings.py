"""Settings of the report: one dataclass per configuration section, the only place a default
lives. ``src/ribwork/schemas/report.schema.yaml`` repeats the defaults for the configuration
loader; a test checks that the two agree.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ribwork.errors import RibworkInputError
from ribwork.settings import SectionSettings


@dataclass(frozen=True)
class ClusterProjectionSettings:
    """The study's wall time projected onto a cluster (section ``report.cluster_projection``): the run's
    measured jobs scheduled on each node count, every node with ``cores_per_node`` cores."""

    nodes: tuple[int, ...] = (1, 2, 4, 8, 16)  # node counts to project the wall time for
    cores_per_node: int = 2  # cores of each node (this project's machines have 2)


@dataclass(frozen=True)
class ReportSettings(SectionSettings):
    """The HTML report (section ``report``)."""

    SECTION = "report"

    title: str = "ribwork: a 50th-percentile-male ribcage with variable rib cortical thickness"
    render_width: int = 1600  # pixels of the rendered 3-D views
    # the whole-ribcage loading chapter: its sites' runs (models.ribcage_loading.sites), figures and tables join
    # the book and `all` (hours per site on one thread, so off unless a configuration asks for it)
    ribcage_loading: bool = False
    cluster_projection: ClusterProjectionSettings = field(default_factory=ClusterProjectionSettings)

    def check(self, where: str = "configuration section 'report'") -> None:
        if self.render_width < 400:
            raise RibworkInputError(f"{where}: 'render_width' = {self.render_width} must be >= 400 pixels")
        c = self.cluster_projection
        if not c.nodes or min(c.nodes) < 1 or c.cores_per_node < 1:
            raise RibworkInputError(f"{where}: 'cluster_projection.nodes' ({list(c.nodes)}) and "
                                    f"'cluster_projection.cores_per_node' ({c.cores_per_node}) must be at least 1")
