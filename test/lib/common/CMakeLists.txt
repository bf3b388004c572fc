# samara_add_test() calls for lib/common
samara_add_test(csv_reader_test SOURCES csv_reader_test.cc LIBS samara::common)
samara_add_test(csv_writer_test SOURCES csv_writer_test.cc LIBS samara::common)
samara_add_test(file_io_test SOURCES file_io_test.cc LIBS samara::common)
samara_add_test(progress_line_test SOURCES progress_line_test.cc LIBS samara::common)
