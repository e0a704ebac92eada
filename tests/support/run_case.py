"""`python run_case.py CASES_FILE FMU CASE`: runs one case of a case module (fmi2/fmi2_cases.py,
fmi3/fmi3_cases.py, ...) on the FMU, in this process; prints "CASE: ok" when it returns.
cases.py starts it, one process per case, so that a crash is a failed test."""
import importlib.util
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent

if __name__ == "__main__":
    path, fmu, case = pathlib.Path(sys.argv[1]), sys.argv[2], sys.argv[3]
    sys.path[:0] = [str(HERE), str(path.parent)]
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = module
    spec.loader.exec_module(module)
    module.CASES[case](module.LIBRARY(fmu))
    print(f"{case}: ok")
