"""refplan's processes and libraries; see README.md, "Layout"."""
