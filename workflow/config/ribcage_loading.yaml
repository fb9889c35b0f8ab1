# Overlay: the whole-ribcage point loading (the paper's third validation stage, its Figure 9) in the workflow and
# its chapter "Whole-ribcage loading" in the book. Use after the base configuration, e.g.
#   --configfile workflow/config/quick.yaml workflow/config/ribcage_loading.yaml
# The sites run are models.ribcage_loading.sites (the upper sternum unless the base configuration says otherwise).
# Cost: one run to 15 % of the chest depth is about an hour on one thread on the quick mesh, 2.5-3.5 h on the
# default mesh.
name: ribcage-loading
description: The base configuration with the whole-ribcage loading stage and its report chapter.

report:
  ribcage_loading: true
