type: object
description: Configuration of the HTML report (Jupyter Book 1.x).
additionalProperties: false
default: {}
properties:
  title:
    type: string
    description: Title of the book.
    default: "ribwork: a 50th-percentile-male ribcage with variable rib cortical thickness"
  render_width:
    type: integer
    minimum: 400
    description: Width in pixels of the rendered 3-D views.
    default: 1600
  ribcage_loading:
    type: boolean
    description: >-
      Add the whole-ribcage loading chapter to the book: the point-loading runs of the sites in
      models.ribcage_loading.sites, their figures and tables become inputs of the book (and so of
      `all`). Hours per site on one thread, so off by default (overlay
      workflow/config/ribcage_loading.yaml).
    default: false
  cluster_projection:
    type: object
    description: >-
      The workflow chapter's projection of the study's wall time onto a cluster: the run's
      measured jobs scheduled on each node count, every node with cores_per_node cores.
    additionalProperties: false
    default: {}
    properties:
      nodes:
        type: array
        items: {type: integer, minimum: 1}
        minItems: 1
        description: Node counts to project the wall time for.
        default: [1, 2, 4, 8, 16]
      cores_per_node:
        type: integer
        minimum: 1
        description: Cores of each node (this project's machines have 2).
        default: 2
