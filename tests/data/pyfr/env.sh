cd /work/fixtures/pyfr
export LD_LIBRARY_PATH=/work/fixtures/pyfr/lib
export PYFR_OPENCL_LIBRARY_PATH="$(ldconfig -p | awk '/libOpenCL.so.1 /{print $NF; exit}')"
export PYFR_CLBLAST_LIBRARY_PATH="$(ldconfig -p | awk '/libclblast.so.1 /{print $NF; exit}')"
export PATH=/work/fixtures/pyfr/venv/bin:$PATH
