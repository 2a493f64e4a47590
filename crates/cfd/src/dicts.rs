//! The `system/` and `constant/` dictionaries of a case: run control with the function
//! objects, discretisation schemes, solution controls, transport and turbulence.

use crate::case::CaseSpec;
use crate::foam::{header, num};
use crate::settings::Turbulence;
use std::fmt::Write;

pub(crate) fn transport(spec: &CaseSpec) -> String {
    format!(
        "{}transportModel Newtonian;\n\nnu {}; // mu / rho = {} Pa s / {} kg/m^3\n",
        header("dictionary", "constant", "transportProperties"),
        num(spec.settings.viscosity_pa_s / spec.density_kg_m3),
        spec.settings.viscosity_pa_s,
        spec.density_kg_m3
    )
}

pub(crate) fn control_dict(spec: &CaseSpec, transient: bool) -> String {
    let s = &spec.settings.solver;
    let mut t = header("dictionary", "system", "controlDict");
    let steady_end = if spec.is_transient() {
        s.start_iterations
    } else {
        s.max_iterations
    };
    let (end, dt, extra) = match transient {
        false => (f64::from(steady_end), 1.0, String::new()),
        true => {
            let sec_h = spec.settings.mesh.cell_size_m / f64::from(spec.settings.mesh.refinement);
            let dt0 = 0.1 * s.max_courant * sec_h / spec.jet_velocity();
            (
                s.end_time_s,
                dt0,
                format!(
                    "adjustTimeStep yes;\nmaxCo {};\nmaxDeltaT 1;\n",
                    num(s.max_courant)
                ),
            )
        }
    };
    let _ = write!(
        t,
        "application {};\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\nendTime {};\ndeltaT {};\n{extra}writeControl {};\nwriteInterval {};\npurgeWrite 1;\nwriteFormat ascii;\nwritePrecision 10;\nwriteCompression off;\ntimeFormat general;\ntimePrecision 10;\nrunTimeModifiable false;\n\n",
        if transient {
            "pimpleFoam"
        } else {
            "simpleFoam"
        },
        num(end),
        num(dt),
        if transient {
            "adjustableRunTime"
        } else {
            "timeStep"
        },
        num(end),
    );
    let every = "        writeControl timeStep;\n        writeInterval 1;\n        log false;\n";
    let _ = write!(
        t,
        "functions\n{{\n    deflectorForce\n    {{\n        type forces;\n        libs (\"libforces.so\");\n{every}        patches (deflector);\n        rho rhoInf;\n        rhoInf {};\n        CofR (0 0 0);\n    }}\n",
        num(spec.density_kg_m3)
    );
    for (name, region, target) in [
        ("flowInlet", "patch", "inlet"),
        ("flowReturn", "patch", "return"),
        ("flowReceiverA", "faceZone", "receiverA"),
        ("flowReceiverB", "faceZone", "receiverB"),
    ] {
        let _ = write!(
            t,
            "    {name}\n    {{\n        type surfaceFieldValue;\n        libs (\"libfieldFunctionObjects.so\");\n{every}        writeFields false;\n        regionType {region};\n        name {target};\n        operation sum;\n        fields (phi);\n    }}\n"
        );
    }
    t.push_str("    pressureRange\n    {\n        type fieldMinMax;\n        libs (\"libfieldFunctionObjects.so\");\n        writeControl timeStep;\n        writeInterval 1;\n        log false;\n        mode component;\n        location false;\n        fields (p);\n    }\n");
    // y+ of the first cells at every written time (laminar and low-Re: `y sqrt(nu
    // |dU/dn|) / nu`; with wall functions, theirs), the cell volumes and, time-resolved,
    // the mean pressure over the averaging window: the cavitation region.
    t.push_str("    yPlus\n    {\n        type yPlus;\n        libs (\"libfieldFunctionObjects.so\");\n        executeControl writeTime;\n        writeControl writeTime;\n        log false;\n    }\n    cellVolumes\n    {\n        type writeCellVolumes;\n        libs (\"libfieldFunctionObjects.so\");\n        writeControl writeTime;\n    }\n");
    if transient {
        let start = s.end_time_s * (1.0 - s.average_fraction);
        let _ = write!(
            t,
            "    pressureMean\n    {{\n        type fieldAverage;\n        libs (\"libfieldFunctionObjects.so\");\n        timeStart {};\n        writeControl writeTime;\n        log false;\n        fields\n        (\n            p\n            {{\n                mean on;\n                prime2Mean off;\n                base time;\n            }}\n        );\n    }}\n",
            num(start)
        );
    }
    t.push_str("}\n");
    t
}

pub(crate) fn fv_schemes(transient: bool) -> String {
    let (ddt, b) = if transient {
        ("backward", "")
    } else {
        ("steadyState", "bounded ")
    };
    format!(
        "{}ddtSchemes\n{{\n    default {ddt};\n}}\n\ngradSchemes\n{{\n    default Gauss linear;\n    grad(U) cellLimited Gauss linear 1;\n}}\n\ndivSchemes\n{{\n    default none;\n    div(phi,U) {b}Gauss linearUpwind grad(U);\n    div(phi,k) {b}Gauss limitedLinear 1;\n    div(phi,omega) {b}Gauss limitedLinear 1;\n    div((nuEff*dev2(T(grad(U))))) Gauss linear;\n}}\n\nlaplacianSchemes\n{{\n    default Gauss linear limited corrected 0.5;\n}}\n\ninterpolationSchemes\n{{\n    default linear;\n}}\n\nsnGradSchemes\n{{\n    default limited corrected 0.5;\n}}\n\nwallDist\n{{\n    method meshWave;\n}}\n",
        header("dictionary", "system", "fvSchemes")
    )
}

pub(crate) fn fv_solution(spec: &CaseSpec, transient: bool) -> String {
    let s = &spec.settings.solver;
    let mut t = header("dictionary", "system", "fvSolution");
    t.push_str("solvers\n{\n    p\n    {\n        solver GAMG;\n        smoother GaussSeidel;\n        tolerance 1e-9;\n        relTol 0.05;\n    }\n    pFinal\n    {\n        $p;\n        relTol 0;\n    }\n    \"(U|k|omega)\"\n    {\n        solver smoothSolver;\n        smoother symGaussSeidel;\n        tolerance 1e-10;\n        relTol 0.1;\n    }\n    \"(U|k|omega)Final\"\n    {\n        $U;\n        relTol 0;\n    }\n}\n\n");
    match transient {
        false => {
            let r = num(s.residual_tolerance);
            let _ = write!(
                t,
                "SIMPLE\n{{\n    nNonOrthogonalCorrectors 1;\n    consistent yes;\n    residualControl\n    {{\n        p {r};\n        U {r};\n        \"(k|omega)\" {r};\n    }}\n}}\n\nrelaxationFactors\n{{\n    fields\n    {{\n        p 0.5;\n    }}\n    equations\n    {{\n        U 0.7;\n        \".*\" 0.7;\n    }}\n}}\n"
            );
        }
        true => {
            t.push_str("PIMPLE\n{\n    nOuterCorrectors 1;\n    nCorrectors 2;\n    nNonOrthogonalCorrectors 1;\n    momentumPredictor yes;\n}\n");
        }
    }
    t
}

pub(crate) fn turbulence(spec: &CaseSpec) -> String {
    let h = header("dictionary", "constant", "turbulenceProperties");
    match spec.settings.turbulence {
        Turbulence::Laminar => format!("{h}simulationType laminar;\n"),
        Turbulence::KOmegaSst => {
            format!(
                "{h}simulationType RAS;\n\nRAS\n{{\n    RASModel kOmegaSST;\n    turbulence on;\n    printCoeffs off;\n}}\n"
            )
        }
    }
}
