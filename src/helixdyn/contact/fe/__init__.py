"""FE-based global flank compliance (paper section 2.1): influence tables of a 3D linear-elastic gear sector.

Modules, in the order the data flows:

* `fe.mesh` — structured hexahedral mesh of a sector of teeth with fillets and rim, swept helically;
* `fe.flank` — flank geometry of the (right-hand) model and the table grid of bilinear hats on the flank;
* `fe.assembly` — stiffness assembly, flank loads, factorisation and the clamped compliance Λ = Gᵀ K⁻¹ G;
* `fe.tables` — `build_flank_tables`: the tables (FE minus the local sub-structure) and their key;
* `fe.cache` — the on-disk cache (`load_or_build`, the builder passed in);
* `fe.compliance` — `FEFlankCompliance`, the runtime interface the LTCA uses (`fe_flank_compliance`);
* `fe.halfspace` — the half-space diagnostic (not used by the LTCA).

scikit-fem (a dependency of helixdyn) is needed to build tables, not to use cached ones. Importing this
package is light; nothing here is imported by ``import helixdyn``.
"""
