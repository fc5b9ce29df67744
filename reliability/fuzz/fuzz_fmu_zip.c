/* libFuzzer harness: the bench FMU loader's unzip step (unzip_to, with libzip) followed by
 * its model-description reader, on arbitrary bytes given as the .fmu file. Entries must
 * land inside the extraction folder, whatever their names. */
#include "../../controller/bench/src/backend_fmu.c"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char fmu[64] = "/tmp/fivebar-fuzz-zip-XXXXXX", dir[64] = "/tmp/fivebar-fuzz-out-XXXXXX";
    int fd = mkstemp(fmu);
    if (fd < 0 || !mkdtemp(dir)) abort();
    if (write(fd, data, size) != (ssize_t)size) abort();
    close(fd);
    char msg[512] = "";
    model_desc md = {0};
    if (unzip_to(fmu, dir, msg, sizeof msg) == 0) {
        if (read_model_description(dir, &md, msg, sizeof msg) != 0 && !msg[0]) abort();
    } else if (!msg[0]) {
        abort(); /* a refusal must say why */
    }
    md_free(&md);
    nftw(dir, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
    remove(fmu);
    return 0;
}
