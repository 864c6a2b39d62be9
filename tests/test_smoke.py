import ehlib


def test_package_imports_from_anywhere():
    assert ehlib.__version__
